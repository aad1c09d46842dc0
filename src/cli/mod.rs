//! The command line: argument parsing, one module per subcommand, and the flag helpers the
//! subcommands share (none imports another subcommand).

pub mod allocator;
pub mod args;
pub mod bench;
pub mod crowd_sizes;
pub mod dispatch;
pub mod eval;
pub mod eval_robots;
pub mod failure_triage;
pub mod flag_list;
pub mod import_sb3;
pub mod inspect;
pub mod output_dir;
pub mod policy_args;
pub mod realism;
pub mod record;
pub mod record_robots;
pub mod reproduce;
pub mod scenario_arg;
pub mod slurm_plan;
pub mod sweep_args;
pub mod team_failures;
pub mod train;

pub use dispatch::{one_line, run};
