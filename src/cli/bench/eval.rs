//! `throng bench eval`: the wall time of one policy's paper sweep (ORCA, SFM and the MPC robot,
//! whose env-steps/s are its decisions per second, simulation included), against the reference's.

use crate::cli::args::BenchArgs;
use std::time::Instant;

/// Seconds the reference needs for one policy's sweep (≈ 45 min at ≈ 40 env-steps/s).
const REFERENCE_SWEEP_S: f64 = 45.0 * 60.0;

/// Runs and prints the sweep of each baseline.
pub fn bench_eval(args: &BenchArgs) -> anyhow::Result<()> {
    use crate::eval::{Baseline, BaselineSpec, PolicySpec, SweepConfig, run_sweep};
    let cfg = SweepConfig::default();
    let mut rows = serde_json::Map::new();
    for kind in [Baseline::Orca, Baseline::Sfm, Baseline::Mpc] {
        let spec = BaselineSpec::new(kind);
        let name = spec.name.clone();
        let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(spec)];
        let start = Instant::now();
        let cells = run_sweep(&specs, &cfg, &|| {})?;
        let secs = start.elapsed().as_secs_f64();
        let steps: u64 = cells
            .iter()
            .flat_map(|c| &c.episodes)
            .map(|e| e.steps as u64)
            .sum();
        rows.insert(
            name,
            serde_json::json!({"sweep_s": secs, "env_steps": steps, "env_steps_per_s": steps as f64 / secs}),
        );
    }
    if args.json {
        println!(
            "{}",
            serde_json::json!({ "eval_sweep": rows, "threads": rayon::current_num_threads() })
        );
    } else {
        println!(
            "one policy's paper sweep (6 densities × 5 seeds × 100 episodes), {} threads",
            rayon::current_num_threads()
        );
        for (name, r) in &rows {
            let secs = r["sweep_s"].as_f64().unwrap_or(f64::NAN);
            println!(
                "{name:>6}: {secs:6.2} s, {:>9.0} env-steps/s ({:.0}× faster than the reference's ≈ 45 min)",
                r["env_steps_per_s"].as_f64().unwrap_or(f64::NAN),
                REFERENCE_SWEEP_S / secs
            );
        }
    }
    Ok(())
}
