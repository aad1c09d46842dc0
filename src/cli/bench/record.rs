//! `throng bench record`: recording an ORCA episode against simulating it, and recording a
//! sweep's failures (what `throng inspect` does) against the sweep.

use crate::cli::args::BenchArgs;
use crate::env::CrowdEnv;
use crate::eval::sweep::{StepObserver, SweepConfig, run_episodes};
use crate::eval::{Baseline, BaselineSpec, PolicySpec, run_sweep};
use crate::viz::rerun_recording::record_episode::{EpisodeMeta, RecordingLog, RecordingObserver};
use crate::viz::triage::{TriageConfig, triage};
use anyhow::{Context, bail};
use std::time::Instant;

/// Density and length of the `bench record` episode.
const RECORD_DENSITY: usize = 21;
const RECORD_STEPS: u32 = 100;

/// Mean seconds per call of `f` over about `seconds` (at least 5 calls, after one warm-up).
fn mean_secs(seconds: f64, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    f()?;
    let start = Instant::now();
    let mut n = 0u32;
    while n < 5 || start.elapsed().as_secs_f64() < seconds {
        f()?;
        n += 1;
    }
    Ok(start.elapsed().as_secs_f64() / f64::from(n))
}

/// One episode simulated, then simulated and recorded.
struct EpisodeTimes {
    /// The layout seed of the episode.
    seed: u64,
    /// Mean seconds to simulate it.
    simulate: f64,
    /// Mean seconds to simulate and record it.
    record: f64,
    /// Size of its recording.
    bytes: usize,
    /// `record / simulate`.
    ratio: f64,
}

/// A sweep, then its failures recorded.
struct InspectTimes {
    /// Seconds of the sweep.
    sweep_s: f64,
    /// Seconds recording its failures.
    triage_s: f64,
    /// Failures recorded.
    recorded: usize,
    /// Size of their recordings.
    triage_bytes: usize,
}

/// Times the recording of one episode and of a sweep's failures, and prints them.
pub fn bench_record(args: &BenchArgs) -> anyhow::Result<()> {
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    let spec = BaselineSpec::new(Baseline::Orca);
    let sweep = SweepConfig::default();
    let EpisodeTimes {
        seed,
        simulate,
        record,
        bytes,
        ratio,
    } = time_episode(args, &spec, &sweep)?;

    // The paper's sweep for ORCA, then its failures recorded (what `throng inspect` does).
    let InspectTimes {
        sweep_s,
        triage_s,
        recorded,
        triage_bytes,
    } = time_inspect(&spec, &sweep)?;
    if args.json {
        println!(
            "{}",
            serde_json::json!({ "record": {
                "density": RECORD_DENSITY, "seed": seed, "steps": RECORD_STEPS,
                "simulate_ms": simulate * 1e3, "record_ms": record * 1e3,
                "ratio": ratio, "bytes": bytes,
            }, "inspect": {
                "sweep_s": sweep_s, "record_failures_s": triage_s, "recordings": recorded,
                "bytes": triage_bytes, "ratio": (sweep_s + triage_s) / sweep_s,
            }})
        );
    } else {
        println!(
            "one {RECORD_STEPS}-step ORCA episode at N = {RECORD_DENSITY} (seed {seed}, episode 0):"
        );
        println!("  simulate          {:8.3} ms", simulate * 1e3);
        println!(
            "  simulate + record {:8.3} ms  ({ratio:.2}× simulating; goal ≤ 2×)",
            record * 1e3
        );
        println!(
            "  file              {:8.1} KiB (goal ≤ 1 MB)",
            bytes as f64 / 1024.0
        );
        println!(
            "ORCA's paper sweep {sweep_s:.2} s; recording its {recorded} capped failures {triage_s:.2} s \
             ({:.1} MiB): inspect = {:.2}× eval's sweep",
            triage_bytes as f64 / (1024.0 * 1024.0),
            (sweep_s + triage_s) / sweep_s
        );
    }
    Ok(())
}

/// The first 100-step ORCA episode at N = 21, simulated and recorded over `--seconds` each.
fn time_episode(
    args: &BenchArgs,
    spec: &BaselineSpec,
    sweep: &SweepConfig,
) -> anyhow::Result<EpisodeTimes> {
    let env_cfg = sweep.env_config(RECORD_DENSITY);
    // The first seed whose episode 0 runs the full 100 steps (ORCA times out).
    let seed = (0..1000u64)
        .find(|&seed| {
            CrowdEnv::new(env_cfg.clone(), seed).is_ok_and(|mut env| {
                run_episodes(spec, &mut env, 1, |_| None, &|| {})
                    .first()
                    .is_some_and(|r| r.steps == RECORD_STEPS)
            })
        })
        .context("no seed below 1000 gives a 100-step ORCA episode at N = 21")?;
    let meta = EpisodeMeta::of_sweep(
        Baseline::Orca.key(),
        &spec.name,
        sweep,
        RECORD_DENSITY,
        seed,
        0,
    );
    let path = std::env::temp_dir().join(format!(
        "throng-bench-{}-{}",
        std::process::id(),
        meta.file_name()
    ));
    let simulate = mean_secs(args.seconds, || {
        let mut env = CrowdEnv::new(env_cfg.clone(), seed)?;
        run_episodes(spec, &mut env, 1, |_| None, &|| {});
        Ok(())
    })?;
    let log: RecordingLog = Default::default();
    let record = mean_secs(args.seconds, || {
        let mut env = CrowdEnv::new(env_cfg.clone(), seed)?;
        run_episodes(
            spec,
            &mut env,
            1,
            |_| {
                Some(Box::new(RecordingObserver::new(
                    meta.clone(),
                    path.clone(),
                    log.clone(),
                )) as Box<dyn StepObserver>)
            },
            &|| {},
        );
        Ok(())
    })?;
    let results = std::mem::take(
        &mut *log
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    );
    let _ = std::fs::remove_file(&path);
    let mut bytes = 0;
    for r in results {
        bytes = r.context("recording failed")?.bytes;
    }
    let ratio = record / simulate;
    Ok(EpisodeTimes {
        seed,
        simulate,
        record,
        bytes,
        ratio,
    })
}

/// ORCA's paper sweep, then its failures recorded with the default triage settings.
fn time_inspect(spec: &BaselineSpec, sweep: &SweepConfig) -> anyhow::Result<InspectTimes> {
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(spec.clone())];
    let start = Instant::now();
    let cells = run_sweep(&specs, sweep, &|| {})?;
    let sweep_s = start.elapsed().as_secs_f64();
    let dir = std::env::temp_dir().join(format!("throng-bench-triage-{}", std::process::id()));
    let start = Instant::now();
    let report = triage(
        spec,
        Baseline::Orca.key(),
        sweep,
        &cells,
        &TriageConfig::default(),
        &dir,
    );
    let triage_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let report = report?;
    let triage_bytes: usize = report.recorded.iter().map(|(_, w)| w.bytes).sum();
    let recorded = report.recorded.len();
    Ok(InspectTimes {
        sweep_s,
        triage_s,
        recorded,
        triage_bytes,
    })
}
