//! What each fitted parameter does (docs/realism.md §5): a fitted set scored with each of its
//! fitted parameters set back to its default ([`start_params`]: the paper's value, the
//! desired-speed factor the one that keeps the observed speed) in turn, on the same scenes, and
//! the change in every realism metric.

use super::fit::{dimensions, start_params, with_value};
use crate::eval::realism::prediction::Predictor;
use crate::eval::realism::report::{SceneResult, score_scene};
use crate::eval::realism::scenes::Scene;
use crate::sim::crowd_params::CrowdParams;
use std::fmt::Write as _;

/// A metric read off a scene's result.
pub type Metric = fn(&SceneResult) -> f64;

/// The metrics an ablation reports, by name, read off a scene's result (the whole-crowd ones 0
/// without a simulated crowd).
pub const METRICS: [(&str, Metric); 8] = [
    ("ade_m", |r| r.prediction.ade),
    ("fde_m", |r| r.prediction.fde),
    ("collision_020", |r| r.prediction.shares_at[0].0),
    ("collision_045", |r| r.prediction.shares_at[1].0),
    ("collision_060", |r| r.prediction.shares_at[2].0),
    ("w1_speed_mps", |r| {
        r.crowd.as_ref().map_or(0.0, |c| c.w1_speed)
    }),
    ("w1_nearest_m", |r| {
        r.crowd.as_ref().map_or(0.0, |c| c.w1_nearest)
    }),
    ("ks_energy", |r| {
        r.crowd.as_ref().map_or(0.0, |c| c.ks_energy)
    }),
];

/// One parameter set back to its default on one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct AblationRow {
    /// The parameter.
    pub parameter: &'static str,
    /// Its fitted value.
    pub fitted: f64,
    /// Its default.
    pub default: f64,
    /// The scene.
    pub scene: String,
    /// [`METRICS`] of the fitted set.
    pub with_fit: [f64; 8],
    /// [`METRICS`] with the parameter at its default.
    pub ablated: [f64; 8],
}

fn metrics(r: &SceneResult) -> [f64; 8] {
    METRICS.map(|(_, f)| f(r))
}

/// Every fitted parameter of `fitted` back to its default in turn, on every scene (prediction
/// and whole-crowd distributions, collisions at `collision_m`).
pub fn ablate(
    scenes: &[Scene],
    fitted: &CrowdParams,
    scale: f64,
    collision_m: f64,
) -> Vec<AblationRow> {
    let model = fitted.model();
    let defaults = start_params(model).named_values();
    let values = fitted.named_values();
    let score = |p: &CrowdParams, s: &Scene| {
        let predictor = Predictor::Model {
            params: p.clone(),
            scale,
        };
        metrics(&score_scene(s, "ablation", &predictor, collision_m, true))
    };
    let base: Vec<[f64; 8]> = scenes.iter().map(|s| score(fitted, s)).collect();
    let mut rows = Vec::new();
    for d in dimensions(model) {
        let find = |v: &[(&str, f64)]| v.iter().find(|(n, _)| *n == d.name).map(|x| x.1);
        let (Some(default), fitted_value) = (find(&defaults), find(&values)) else {
            continue;
        };
        // a fixed desired speed has no factor to set back
        let Some(fitted_value) = fitted_value else {
            continue;
        };
        let changed = with_value(fitted, d.name, default);
        for (s, with_fit) in scenes.iter().zip(&base) {
            rows.push(AblationRow {
                parameter: d.name,
                fitted: fitted_value,
                default,
                scene: s.name.clone(),
                with_fit: *with_fit,
                ablated: score(&changed, s),
            });
        }
    }
    rows
}

/// `ablation.csv`: one line per parameter and scene, each metric fitted, ablated and their
/// difference (ablated − fitted).
pub fn ablation_csv(model: &str, rows: &[AblationRow]) -> String {
    let mut s = String::from("set,parameter,fitted_value,default_value,scene");
    for (m, _) in METRICS {
        let _ = write!(s, ",{m},{m}_ablated,{m}_change");
    }
    s.push('\n');
    for r in rows {
        let _ = write!(
            s,
            "{model},{},{:.6},{:.6},{}",
            r.parameter, r.fitted, r.default, r.scene
        );
        for k in 0..METRICS.len() {
            let _ = write!(
                s,
                ",{:.6},{:.6},{:.6}",
                r.with_fit[k],
                r.ablated[k],
                r.ablated[k] - r.with_fit[k]
            );
        }
        s.push('\n');
    }
    s
}

/// `ablation.md`: per parameter, the mean change over the scenes in every metric.
pub fn ablation_table(model: &str, rows: &[AblationRow]) -> String {
    let mut s = format!(
        "| {model}: parameter → default | fitted | default | {} |\n|---|---|---|{}\n",
        METRICS.map(|m| format!("Δ {}", m.0)).join(" | "),
        "---|".repeat(METRICS.len())
    );
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.parameter) {
            names.push(r.parameter);
        }
    }
    for n in names {
        let of: Vec<&AblationRow> = rows.iter().filter(|r| r.parameter == n).collect();
        let k = of.len() as f64;
        let cells: Vec<String> = (0..METRICS.len())
            .map(|m| {
                let mean = of.iter().map(|r| r.ablated[m] - r.with_fit[m]).sum::<f64>() / k;
                format!("{mean:+.3}")
            })
            .collect();
        let _ = writeln!(
            s,
            "| {n} | {:.3} | {:.3} | {} |",
            of[0].fitted,
            of[0].default,
            cells.join(" | ")
        );
    }
    s
}
