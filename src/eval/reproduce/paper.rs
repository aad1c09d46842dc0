//! The authors' per-seed results (docs/reference-mode.md §14): their three CSVs, compiled in from `tests/data/`
//! so every report can stand the paper's numbers beside throng's.

use super::metric::Metric;
use super::paper_agents::{Agent, Condition, Table};
use crate::eval::metrics::CellMetrics;

/// One row of an authors' CSV (one agent × condition × density × seed, 100 episodes).
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRow {
    /// The agent.
    pub agent: Agent,
    /// The observation condition (`Kcap+Sort` outside T9).
    pub condition: Condition,
    /// Pedestrians.
    pub density: usize,
    /// Layout (= model) seed.
    pub seed: u64,
    /// The row's metrics.
    pub metrics: CellMetrics,
}

/// The authors' CSV text of `table`.
pub fn csv_text(table: Table) -> &'static str {
    match table {
        Table::Main => include_str!("../../../tests/data/results_random.csv"),
        Table::RewardAblation => {
            include_str!("../../../tests/data/pss_ablation_random_results.csv")
        }
        Table::KcapAblation => include_str!("../../../tests/data/kcap_ablation_random.csv"),
    }
}

/// Parses one of the authors' CSVs (their schema, with or without a `condition` column).
///
/// # Errors
/// A malformed file: the message names the line and column.
pub fn parse_rows(text: &str) -> Result<Vec<PaperRow>, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("no '{name}' column"))
    };
    let (agent, density, seed, eps) = (
        col("agent")?,
        col("density")?,
        col("seed")?,
        col("num_episodes")?,
    );
    let metric_cols = Metric::ALL
        .into_iter()
        .map(|m| col(m.column()))
        .collect::<Result<Vec<_>, _>>()?;
    let condition = col("condition").ok();
    let mut out = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| e.to_string())?;
        let at = |i: usize| rec.get(i).unwrap_or_default();
        let bad = |what: &str, i: usize| format!("line {}: bad {what} '{}'", line + 2, at(i));
        let num = |i: usize, what: &str| at(i).parse::<f64>().map_err(|_| bad(what, i));
        out.push(PaperRow {
            agent: Agent::parse(at(agent)).ok_or_else(|| bad("agent", agent))?,
            condition: match condition {
                Some(c) => Condition::parse(at(c)).ok_or_else(|| bad("condition", c))?,
                None => Condition::KcapSort,
            },
            density: at(density).parse().map_err(|_| bad("density", density))?,
            seed: at(seed).parse().map_err(|_| bad("seed", seed))?,
            metrics: {
                let mut v = [0.0; 7];
                for ((x, &c), m) in v.iter_mut().zip(&metric_cols).zip(Metric::ALL) {
                    *x = num(c, m.column())?;
                }
                let n = at(eps).parse().map_err(|_| bad("num_episodes", eps))?;
                Metric::cell(v, n)
            },
        });
    }
    Ok(out)
}

/// The paper's rows of `table`.
pub fn paper_rows(table: Table) -> Vec<PaperRow> {
    // NOTE: the texts are compiled in and parsed by a test; failure would be a build bug.
    parse_rows(csv_text(table)).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_csvs_parse_with_every_agent_density_and_seed() {
        let main = paper_rows(Table::Main);
        assert_eq!(main.len(), 6 * 7 * 5);
        let abl = paper_rows(Table::RewardAblation);
        assert_eq!(abl.len(), 3 * 7 * 5);
        let kcap = paper_rows(Table::KcapAblation);
        assert_eq!(kcap.len(), 4 * 4 * 7 * 5);
        for t in Table::ALL {
            for r in paper_rows(t) {
                assert!(t.agents().contains(&r.agent), "{t:?} {r:?}");
                assert!(t.conditions().contains(&r.condition));
                assert_eq!(r.metrics.num_episodes, 100);
            }
        }
        // docs/reference-mode.md §14 T1: PSS_Social at N = 11, seed 10.
        let r = main
            .iter()
            .find(|r| r.agent == Agent::PssSocial && r.density == 11 && r.seed == 10)
            .unwrap();
        assert_eq!(r.metrics.safe_success_rate, 0.95);
        assert!(parse_rows("agent,density\nX,1\n").is_err());
    }
}
