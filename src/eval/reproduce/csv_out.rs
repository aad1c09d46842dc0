//! The reproduction's CSVs: the authors' three schemas, column for column (their scripts read
//! ours), and a tidy `summary.csv` with the paper's cell beside each of throng's.

use super::aggregate::{Stat, ours, papers};
use super::metric::Metric;
use super::paper::paper_rows;
use super::paper_agents::{Agent, Condition, Table};
use super::run::{Row, densities};
use crate::eval::error::EvalError;
use crate::eval::output_files::{csv_err, py_float, write_atomic};
use crate::eval::results_csv::PER_SEED_COLUMNS;
use std::path::Path;

/// The analytic agents' seed order in the authors' CSVs (learned agents: sorted as text).
const ANALYTIC_SEED_ORDER: [u64; 5] = [42, 123, 456, 9, 10];

/// The columns of `table`'s CSV: the per-seed schema, plus `condition` after `seed` in T9's.
pub fn columns(table: Table) -> Vec<&'static str> {
    let mut c = PER_SEED_COLUMNS.to_vec();
    if table == Table::KcapAblation {
        c.insert(4, "condition");
    }
    c
}

/// The rows of `table` in the authors' order: density, then condition, agent, seed.
pub fn table_rows(rows: &[Row], table: Table) -> Vec<&Row> {
    let seed_rank = |a: Agent, s: u64| {
        if a.analytic().is_some() {
            let k = ANALYTIC_SEED_ORDER.iter().position(|&x| x == s);
            (k.unwrap_or(ANALYTIC_SEED_ORDER.len()), s.to_string())
        } else {
            (0, s.to_string())
        }
    };
    let mut out: Vec<&Row> = rows
        .iter()
        .filter(|r| table.agents().contains(&r.agent) && table.conditions().contains(&r.condition))
        .collect();
    let agent_rank = |a: Agent| table.agents().iter().position(|&x| x == a);
    out.sort_by_key(|r| {
        (
            r.cell.density,
            r.condition,
            agent_rank(r.agent),
            seed_rank(r.agent, r.cell.seed),
        )
    });
    out
}

fn flush(w: &mut csv::Writer<std::fs::File>, path: &Path) -> Result<(), EvalError> {
    w.flush().map_err(|cause| EvalError::Output {
        path: path.to_path_buf(),
        cause,
    })
}

/// Writes `table`'s CSV (the authors' schema) into `dir`.
///
/// # Errors
/// The file cannot be written.
pub fn write_table(dir: &Path, rows: &[Row], table: Table) -> Result<(), EvalError> {
    let path = dir.join(table.file_name());
    write_atomic(&path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err(&path))?;
        w.write_record(columns(table)).map_err(csv_err(&path))?;
        for r in table_rows(rows, table) {
            let m = &r.cell.metrics;
            let mut rec = vec![
                r.agent.paper_name().to_string(),
                r.cell.density.to_string(),
                "random".to_string(),
                r.cell.seed.to_string(),
            ];
            if table == Table::KcapAblation {
                rec.push(r.condition.name().to_string());
            }
            rec.extend(Metric::ALL.map(|k| py_float(k.of(m))));
            rec.push(m.num_episodes.to_string());
            w.write_record(&rec).map_err(csv_err(&path))?;
        }
        flush(&mut w, &path)
    })
}

/// The `summary.csv` columns.
pub const SUMMARY_COLUMNS: [&str; 8] = [
    "agent",
    "condition",
    "density",
    "metric",
    "mean",
    "std",
    "paper_mean",
    "paper_std",
];

/// The (agent, condition) groups of the summary: `main` for the paper's observation in T1–T8,
/// and T9's four conditions for its agents.
pub fn summary_groups(rows: &[Row]) -> Vec<(Agent, Condition, &'static str)> {
    let mut out = Vec::new();
    for a in Agent::ALL {
        if !rows.iter().any(|r| r.agent == a) {
            continue;
        }
        out.push((a, Condition::KcapSort, "main"));
        if Table::KcapAblation.agents().contains(&a) {
            out.extend(Condition::ALL.map(|c| (a, c, c.name())));
        }
    }
    out
}

/// Writes `summary.csv`: one line per agent × condition × density × metric; rates as fractions
/// like the authors' CSVs; std is the sample std over seeds; the paper's cell over the same seeds
/// (empty where the paper has no such cell).
///
/// # Errors
/// The file cannot be written.
pub fn write_summary(dir: &Path, rows: &[Row], seeds: &[u64]) -> Result<(), EvalError> {
    let path = dir.join("summary.csv");
    let paper: Vec<_> = Table::ALL.into_iter().flat_map(paper_rows).collect();
    let opt = |s: Option<Stat>, f: fn(Stat) -> f64| s.map(|s| py_float(f(s))).unwrap_or_default();
    let densities = densities(rows);
    write_atomic(&path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err(&path))?;
        w.write_record(SUMMARY_COLUMNS).map_err(csv_err(&path))?;
        for (a, c, label) in summary_groups(rows) {
            for &n in &densities {
                for m in Metric::ALL {
                    let Some(s) = ours(rows, a, c, n, m) else {
                        continue;
                    };
                    let p = papers(&paper, a, c, n, seeds, m);
                    w.write_record([
                        a.paper_name().to_string(),
                        label.to_string(),
                        n.to_string(),
                        m.column().to_string(),
                        py_float(s.mean),
                        py_float(s.std),
                        opt(p, |s| s.mean),
                        opt(p, |s| s.std),
                    ])
                    .map_err(csv_err(&path))?;
                }
            }
        }
        flush(&mut w, &path)
    })
}
