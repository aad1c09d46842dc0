//! A realism run: each scene scored (prediction, collisions, whole-crowd distributions), its CSVs
//! (`realism.csv`, `fundamental_diagram.csv`), the markdown summary and, with plots, the
//! fundamental diagram and the speed and nearest-neighbour distributions per scene.

use super::crowd::simulate_crowd;
use super::distributions::{
    CrowdStats, crowd_stats, fundamental_diagram, kolmogorov_smirnov, wasserstein_1,
};
use super::prediction::{PredictionScore, Predictor, scene_windows, score_windows};
use super::scenes::Scene;
use super::windows::PREDICTED_ROWS;
use crate::eval::charts::{XyFigure, write_xy_figure};
use crate::eval::error::EvalError;
use crate::eval::output_files::write_text;
use std::fmt::Write as _;
use std::path::Path;

/// The whole-crowd comparison of one scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrowdComparison {
    /// W1 of the speed distributions, m/s.
    pub w1_speed: f64,
    /// KS distance of the speed distributions.
    pub ks_speed: f64,
    /// W1 of the nearest-neighbour distance distributions, m.
    pub w1_nearest: f64,
    /// KS of the nearest-neighbour distributions.
    pub ks_nearest: f64,
    /// W1 of the interaction-energy distributions (s⁻²).
    pub w1_energy: f64,
    /// KS of the interaction-energy distributions.
    pub ks_energy: f64,
    /// The recorded crowd's statistics.
    pub recorded: CrowdStats,
    /// The simulated crowd's.
    pub simulated: CrowdStats,
}

/// One scene's results for one model.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneResult {
    /// Model name (`cv`, `sfm`, `orca`, `ttc`, or a parameter file's stem).
    pub model: String,
    /// Scene name.
    pub scene: String,
    /// Row period of its files, s.
    pub row_period_s: f64,
    /// Prediction scores.
    pub prediction: PredictionScore,
    /// Whole-crowd comparison (none for the constant-velocity model).
    pub crowd: Option<CrowdComparison>,
}

impl SceneResult {
    /// The prediction horizon in seconds: 12 rows of the file's clock.
    pub fn horizon_s(&self) -> f64 {
        PREDICTED_ROWS as f64 * self.row_period_s
    }
}

/// The recorded and simulated crowd statistics of a scene (all its recordings pooled).
pub fn compare_crowd(scene: &Scene, predictor: &Predictor) -> Option<CrowdComparison> {
    let Predictor::Model { params, scale } = predictor else {
        return None;
    };
    let mut recorded = CrowdStats::default();
    let mut simulated = CrowdStats::default();
    for rec in &scene.recordings {
        let r = crowd_stats(&rec.tracks, rec.row_period_s);
        let s = crowd_stats(&simulate_crowd(rec, params, *scale), rec.row_period_s);
        for (into, from) in [(&mut recorded, r), (&mut simulated, s)] {
            into.speed.extend(from.speed);
            into.nearest.extend(from.nearest);
            into.energy.extend(from.energy);
            into.density_speed.extend(from.density_speed);
        }
    }
    Some(CrowdComparison {
        w1_speed: wasserstein_1(&recorded.speed, &simulated.speed),
        ks_speed: kolmogorov_smirnov(&recorded.speed, &simulated.speed),
        w1_nearest: wasserstein_1(&recorded.nearest, &simulated.nearest),
        ks_nearest: kolmogorov_smirnov(&recorded.nearest, &simulated.nearest),
        w1_energy: wasserstein_1(&recorded.energy, &simulated.energy),
        ks_energy: kolmogorov_smirnov(&recorded.energy, &simulated.energy),
        recorded,
        simulated,
    })
}

/// Scores `predictor` on `scene`: every window, and (models only) the whole crowd.
pub fn score_scene(
    scene: &Scene,
    model: &str,
    predictor: &Predictor,
    collision_m: f64,
    distributions: bool,
) -> SceneResult {
    let windows = scene_windows(&scene.recordings, 1);
    SceneResult {
        model: model.to_string(),
        scene: scene.name.clone(),
        row_period_s: scene.recordings[0].row_period_s,
        prediction: score_windows(&scene.recordings, &windows, predictor, collision_m),
        crowd: if distributions {
            compare_crowd(scene, predictor)
        } else {
            None
        },
    }
}

/// Header of `realism.csv`.
pub const CSV_HEADER: &str = "model,scene,row_period_s,horizon_s,windows,ade_m,fde_m,collision_share,recorded_collision_share,w1_speed_mps,ks_speed,w1_nearest_m,ks_nearest,w1_energy,ks_energy,collision_share_020,recorded_collision_share_020,collision_share_045,recorded_collision_share_045,collision_share_060,recorded_collision_share_060";

/// One `realism.csv` row.
pub fn csv_row(r: &SceneResult) -> String {
    let p = &r.prediction;
    let c = r.crowd.as_ref();
    let opt = |f: fn(&CrowdComparison) -> f64| c.map_or(String::new(), |c| format!("{:.6}", f(c)));
    let shares: Vec<String> = p
        .shares_at
        .iter()
        .map(|(a, b)| format!("{a:.6},{b:.6}"))
        .collect();
    format!(
        "{},{},{:.6},{:.3},{},{:.6},{:.6},{:.6},{:.6},{},{},{},{},{},{},{}",
        r.model,
        r.scene,
        r.row_period_s,
        r.horizon_s(),
        p.windows,
        p.ade,
        p.fde,
        p.collision_share,
        p.recorded_collision_share,
        opt(|c| c.w1_speed),
        opt(|c| c.ks_speed),
        opt(|c| c.w1_nearest),
        opt(|c| c.ks_nearest),
        opt(|c| c.w1_energy),
        opt(|c| c.ks_energy),
        shares.join(","),
    )
}

/// The markdown summary of `results` (one row per model and scene, then each model's mean).
pub fn summary_table(results: &[SceneResult]) -> String {
    let mut s = String::from(
        "| model | scene | horizon s | windows | ADE m | FDE m | collisions % | recorded % | W1 speed m/s | W1 NN m | KS energy |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let cell = |c: Option<&CrowdComparison>, f: fn(&CrowdComparison) -> f64, digits: usize| {
        c.map_or("–".to_string(), |c| format!("{:.*}", digits, f(c)))
    };
    let mut models: Vec<&str> = Vec::new();
    for r in results {
        if !models.contains(&r.model.as_str()) {
            models.push(&r.model);
        }
        let p = &r.prediction;
        let c = r.crowd.as_ref();
        let _ = writeln!(
            s,
            "| {} | {} | {:.1} | {} | {:.2} | {:.2} | {:.1} | {:.1} | {} | {} | {} |",
            r.model,
            r.scene,
            r.horizon_s(),
            p.windows,
            p.ade,
            p.fde,
            100.0 * p.collision_share,
            100.0 * p.recorded_collision_share,
            cell(c, |c| c.w1_speed, 3),
            cell(c, |c| c.w1_nearest, 3),
            cell(c, |c| c.ks_energy, 3),
        );
    }
    for m in models {
        let rows: Vec<&SceneResult> = results.iter().filter(|r| r.model == m).collect();
        let n = rows.len() as f64;
        let mean =
            |f: fn(&PredictionScore) -> f64| rows.iter().map(|r| f(&r.prediction)).sum::<f64>() / n;
        let _ = writeln!(
            s,
            "| {m} | mean of {} | | | {:.2} | {:.2} | {:.1} | {:.1} | | | |",
            rows.len(),
            mean(|p| p.ade),
            mean(|p| p.fde),
            100.0 * mean(|p| p.collision_share),
            100.0 * mean(|p| p.recorded_collision_share),
        );
    }
    s
}

/// Writes `realism.csv`, `fundamental_diagram.csv` and `summary.md` into `dir`, and with
/// `plot` the figures `fd_<scene>`, `speed_<scene>`, `nearest_<scene>` (PNG + SVG).
///
/// # Errors
/// The folder or a file cannot be written.
pub fn write_results(dir: &Path, results: &[SceneResult], plot: bool) -> Result<(), EvalError> {
    std::fs::create_dir_all(dir).map_err(|cause| EvalError::Output {
        path: dir.to_path_buf(),
        cause,
    })?;
    let mut csv = format!("{CSV_HEADER}\n");
    let mut fd = String::from("model,scene,crowd,density_per_m2,mean_speed_mps,std_speed_mps\n");
    for r in results {
        csv.push_str(&csv_row(r));
        csv.push('\n');
        if let Some(c) = &r.crowd {
            for (who, stats) in [("recorded", &c.recorded), ("simulated", &c.simulated)] {
                for (d, m, sd) in fundamental_diagram(&stats.density_speed) {
                    let _ = writeln!(fd, "{},{},{who},{d:.3},{m:.6},{sd:.6}", r.model, r.scene);
                }
            }
        }
    }
    write_text(&dir.join("realism.csv"), &csv)?;
    write_text(&dir.join("fundamental_diagram.csv"), &fd)?;
    write_text(&dir.join("summary.md"), &summary_table(results))?;
    if plot {
        for r in results {
            let Some(c) = &r.crowd else { continue };
            let line = |who: &str, pts| (who.to_string(), pts);
            write_xy_figure(
                dir,
                &format!("fd_{}_{}", r.model, r.scene),
                &XyFigure {
                    title: format!("{}: speed vs local density ({})", r.scene, r.model),
                    x_desc: "pedestrians within 2 m, per m²".into(),
                    y_desc: "mean speed, m/s (±std)".into(),
                    lines: vec![
                        line("recorded", fundamental_diagram(&c.recorded.density_speed)),
                        line(&r.model, fundamental_diagram(&c.simulated.density_speed)),
                    ],
                },
            )?;
            for (stem, what, unit, get) in [
                (
                    "speed",
                    "walking speed",
                    "m/s",
                    (|s: &CrowdStats| &s.speed) as fn(&CrowdStats) -> &Vec<f64>,
                ),
                (
                    "nearest",
                    "nearest-neighbour distance",
                    "m",
                    |s: &CrowdStats| &s.nearest,
                ),
            ] {
                write_xy_figure(
                    dir,
                    &format!("{stem}_{}_{}", r.model, r.scene),
                    &XyFigure {
                        title: format!("{}: {what} ({})", r.scene, r.model),
                        x_desc: unit.into(),
                        y_desc: "share of samples per bin".into(),
                        lines: vec![
                            line("recorded", histogram(get(&c.recorded))),
                            line(&r.model, histogram(get(&c.simulated))),
                        ],
                    },
                )?;
            }
        }
    }
    Ok(())
}

/// A normalised histogram of `v` over [0, its 99th percentile] in 40 bins, as (bin centre,
/// share, 0) points.
fn histogram(v: &[f64]) -> Vec<(f64, f64, f64)> {
    if v.is_empty() {
        return Vec::new();
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let top = s[((s.len() - 1) as f64 * 0.99) as usize].max(1e-6);
    let bins = 40usize;
    let w = top / bins as f64;
    let mut counts = vec![0usize; bins];
    for &x in &s {
        if x <= top {
            counts[((x / w) as usize).min(bins - 1)] += 1;
        }
    }
    counts
        .iter()
        .enumerate()
        .map(|(k, &c)| ((k as f64 + 0.5) * w, c as f64 / s.len() as f64, 0.0))
        .collect()
}
