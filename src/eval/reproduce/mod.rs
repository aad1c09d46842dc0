//! `throng reproduce`: the paper's whole evaluation (docs/reference-mode.md §14) — every agent × its seeds, the
//! reward ablation and the observation ablation — as the authors' three CSVs, a tidy
//! `summary.csv`, figures and `REPORT.md` with throng beside the paper cell by cell.

pub mod aggregate;
pub mod claims;
pub mod csv_out;
pub mod figures;
pub mod intervals;
pub mod metric;
pub mod paper;
pub mod paper_agents;
pub mod plan;
pub mod report;
pub mod run;
pub mod slurm_script;

pub use paper_agents::{Agent, Condition, Table};
pub use run::{Entry, Protocol, Row, run_all};
