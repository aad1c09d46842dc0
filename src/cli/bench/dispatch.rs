//! `throng bench <target>`: the target's bench.

use super::env::bench_env;
use super::eval::bench_eval;
use super::realism::bench_realism;
use super::record::bench_record;
use super::replay::bench_replay;
use super::robots::bench_robots;
use super::stats::bench_stats;
use super::train::bench_train;
use crate::cli::args::{BenchArgs, BenchTarget};

/// Runs the benchmark and prints its figures.
///
/// # Errors
/// A density outside 1..=24, zero envs, or a non-positive duration.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    match args.target {
        BenchTarget::Env => bench_env(&args),
        BenchTarget::Eval => bench_eval(&args),
        BenchTarget::Train => bench_train(&args),
        BenchTarget::Record => bench_record(&args),
        BenchTarget::Replay => bench_replay(&args),
        BenchTarget::Stats => bench_stats(&args),
        BenchTarget::Realism => bench_realism(&args),
        BenchTarget::Robots => bench_robots(&args),
    }
}
