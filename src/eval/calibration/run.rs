//! One calibration: every leave-one-scene-out fold fitted and scored on its held-out scene
//! beside the constant-velocity floor and the paper's settings, and optionally one set fitted
//! on all the shipping scenes; each fitted set written as a `throng.crowd/1` file, with
//! `fits.csv`, `heldout.csv` and `summary.md`.

use super::fit::{Fit, FitSpec, dimensions, fit, leave_one_out, on_bounds};
use crate::eval::output_files::write_text;
use crate::eval::realism::error::RealismError;
use crate::eval::realism::prediction::Predictor;
use crate::eval::realism::report::score_scene;
use crate::eval::realism::scenes::Scene;
use crate::sim::crowd_params::CrowdParams;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// What one calibration fits and where it writes.
pub struct Calibration<'a> {
    /// The model's name as the user gave it (`sfm`, `orca`): file names and table labels.
    pub model_name: &'a str,
    /// The fit's settings (model, seed, scale, generations, population, stride).
    pub spec: FitSpec,
    /// The scenes each fold leaves one of out.
    pub scenes: &'a [Scene],
    /// The scenes of the shipped set (fitted on all of them), or none.
    pub ship: &'a [&'a Scene],
    /// The shipped set's file stem (default `ucy_<model>`).
    pub ship_name: Option<&'a str>,
    /// The output folder, already prepared.
    pub out: &'a Path,
}

/// One line of `fits.csv`: the held-out scene (`none` for the shipped fit), the scenes fitted
/// on, the fitted values, the objective, the evaluations, the seconds and the parameters on a
/// bound of the search box (`;`-separated, empty when none).
fn fit_row(held_out: &str, f: &Fit, seconds: f64) -> String {
    // the fitted values only, in the header's order (a TTC set also holds unfitted constants)
    let all = f.params.named_values();
    let values: Vec<String> = dimensions(f.params.model())
        .iter()
        .map(|d| {
            all.iter()
                .find(|(n, _)| *n == d.name)
                .map_or(String::new(), |(_, v)| format!("{v:.6}"))
        })
        .collect();
    format!(
        "{held_out},{},{},{:.6},{},{seconds:.1},{}\n",
        f.fitted_on.join("+"),
        values.join(","),
        f.objective,
        f.evaluations,
        on_bounds(&f.params).join(";")
    )
}

/// Runs every fold, then the shipped fit, writing as it goes; returns the summary table.
///
/// # Errors
/// A fit that fails, or a file that cannot be written.
pub fn calibrate(c: &Calibration<'_>) -> Result<String, RealismError> {
    let spec = &c.spec;
    let dims = dimensions(spec.model);
    let mut fits_csv = format!(
        "held_out,fitted_on,{},objective,evaluations,seconds,on_bound\n",
        dims.map(|d| d.name).join(",")
    );
    let mut held_csv = String::from(
        "held_out,model,windows,ade_m,fde_m,collision_share,recorded_collision_share,w1_speed_mps,w1_nearest_m,ks_energy\n",
    );
    let mut table = String::from(
        "| held out | model | ADE m | FDE m | collisions % | recorded % | W1 speed m/s | W1 NN m | KS energy |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let fits = leave_one_out(c.scenes, |training| {
        let t = Instant::now();
        let f = fit(training, spec);
        (f, t.elapsed().as_secs_f64())
    });
    let predictor = |p: &CrowdParams| Predictor::Model {
        params: p.clone(),
        scale: spec.scale,
    };
    for (held_out, (f, seconds)) in fits {
        let f = f?;
        fits_csv.push_str(&fit_row(&held_out, &f, seconds));
        let file = c
            .out
            .join(format!("{}_without_{held_out}.toml", c.model_name));
        write_text(
            &file,
            &f.params.to_toml(&format!(
                "fitted by throng calibrate (seed {}) on {}; held out: {held_out}",
                spec.seed,
                f.fitted_on.join(", ")
            )),
        )?;
        let scene = c
            .scenes
            .iter()
            .find(|s| s.name == held_out)
            .ok_or_else(|| RealismError::Input(format!("scene {held_out} vanished")))?;
        for (label, p) in [
            ("cv", Predictor::ConstantVelocity),
            (c.model_name, predictor(&CrowdParams::paper(spec.model))),
            ("fitted", predictor(&f.params)),
        ] {
            let scored = score_scene(scene, label, &p, spec.collision_m, true);
            let r = scored.prediction;
            let simulated = scored.crowd.is_some();
            let c = scored.crowd.unwrap_or_default();
            let dist = |v: f64| {
                if !simulated {
                    String::new()
                } else {
                    format!("{v:.6}")
                }
            };
            let _ = writeln!(
                held_csv,
                "{held_out},{label},{},{:.6},{:.6},{:.6},{:.6},{},{},{}",
                r.windows,
                r.ade,
                r.fde,
                r.collision_share,
                r.recorded_collision_share,
                dist(c.w1_speed),
                dist(c.w1_nearest),
                dist(c.ks_energy)
            );
            let cell = |v: f64| {
                if !simulated {
                    "–".to_string()
                } else {
                    format!("{v:.3}")
                }
            };
            let _ = writeln!(
                table,
                "| {held_out} | {label} | {:.3} | {:.3} | {:.1} | {:.1} | {} | {} | {} |",
                r.ade,
                r.fde,
                100.0 * r.collision_share,
                100.0 * r.recorded_collision_share,
                cell(c.w1_speed),
                cell(c.w1_nearest),
                cell(c.ks_energy)
            );
        }
        eprintln!(
            "held out {held_out}: fitted in {seconds:.1} s ({} evaluations)",
            f.evaluations
        );
    }
    if !c.ship.is_empty() {
        let t = Instant::now();
        let f = fit(c.ship, spec)?;
        let stem = c
            .ship_name
            .map_or_else(|| format!("ucy_{}", c.model_name), str::to_string);
        write_text(
            &c.out.join(format!("{stem}.toml")),
            &f.params.to_toml(&format!(
                "fitted by throng calibrate (seed {}) on {}",
                spec.seed,
                f.fitted_on.join(", ")
            )),
        )?;
        fits_csv.push_str(&fit_row("none", &f, t.elapsed().as_secs_f64()));
    }
    write_text(&c.out.join("fits.csv"), &fits_csv)?;
    write_text(&c.out.join("heldout.csv"), &held_csv)?;
    write_text(&c.out.join("summary.md"), &table)?;
    Ok(table)
}
