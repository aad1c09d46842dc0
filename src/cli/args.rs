//! Command-line arguments (clap derive). Flag names follow config keys (`n_peds` ↔ `--n-peds`).

use clap::{Args, Parser, Subcommand, ValueEnum};

/// throng: simulate, train, evaluate and inspect robot navigation in dense crowds.
#[derive(Parser, Debug)]
#[command(name = "throng", version, about, long_about = None)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Measure throughput (env-steps/s).
    Bench(BenchArgs),
}

/// `throng bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// What to measure.
    #[arg(value_enum)]
    pub target: BenchTarget,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seconds to measure each figure (after a short warm-up).
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
    /// Pedestrian counts to measure.
    #[arg(long, value_delimiter = ',', default_values_t = [11usize, 16, 21])]
    pub densities: Vec<usize>,
    /// Envs in the vectorised figure.
    #[arg(long, default_value_t = 64)]
    pub n_envs: usize,
}

/// Benchmarks.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchTarget {
    /// The environment: one thread, then a VecEnv on all cores.
    Env,
}
