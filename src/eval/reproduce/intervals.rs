//! The report's "Intervals": for every agent of a section in the paper's observation, safe
//! success per density as the mean and the interquartile mean over seeds, each with its 95 %
//! stratified-bootstrap interval, and per density band the optimality gap to 100 % safe success
//! (rliable's aggregates: runs = seeds, tasks = densities; docs/evaluation.md).

use super::claims::{BANDS, scores, throng_points};
use super::paper_agents::{Agent, Condition};
use super::run::Row;
use crate::eval::statistics::{
    BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Interval, Scores, interval, iqm, mean_of_task_means,
    optimality_gap,
};
use std::fmt::Write as _;

fn pct(iv: &Interval) -> String {
    if iv.estimate.is_nan() {
        return "—".into();
    }
    format!(
        "{:.1} [{:.1}, {:.1}]",
        100.0 * iv.estimate,
        100.0 * iv.low,
        100.0 * iv.high
    )
}

fn ci(s: &Scores, stat: fn(&Scores) -> f64) -> Interval {
    interval(s, stat, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED)
}

fn gap(s: &Scores) -> f64 {
    optimality_gap(s, 1.0)
}

/// The "Intervals" section of one section's `rows` (`title` names it).
pub fn intervals_markdown(title: &str, rows: &[Row]) -> String {
    let mut densities: Vec<usize> = rows.iter().map(|r| r.cell.density).collect();
    densities.sort_unstable();
    densities.dedup();
    let agents: Vec<Agent> = Agent::ALL
        .into_iter()
        .filter(|a| {
            rows.iter()
                .any(|r| r.agent == *a && r.condition == Condition::KcapSort)
        })
        .collect();
    let mut s = String::new();
    if agents.is_empty() {
        return s;
    }
    let _ = writeln!(s, "\n## Intervals: safe success %, {title}\n");
    s.push_str(
        "Per density, the mean and the interquartile mean (IQM) over seeds, each with its 95 % \
         stratified-bootstrap interval (50,000 resamples, seeded); per band, the optimality gap \
         to 100 % (how far the runs fall short of it on average). Runs are seeds, tasks are \
         densities (rliable's definitions: docs/evaluation.md).\n\n",
    );
    let mut head = String::from("| agent | statistic |");
    let mut rule = String::from("|---|---|");
    for n in &densities {
        let _ = write!(head, " N={n} |");
        rule.push_str("---|");
    }
    for (band, _) in &BANDS {
        let _ = write!(head, " gap, {band} |");
        rule.push_str("---|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for a in agents {
        let points = throng_points(rows, a);
        for (name, stat) in [
            ("mean", mean_of_task_means as fn(&Scores) -> f64),
            ("IQM", iqm),
        ] {
            let _ = write!(s, "| {} | {name} |", a.paper_name());
            for &n in &densities {
                let _ = write!(s, " {} |", pct(&ci(&scores(&points, &[n]), stat)));
            }
            for (_, band) in &BANDS {
                if name == "mean" {
                    let in_band: Vec<usize> = densities
                        .iter()
                        .copied()
                        .filter(|n| band.contains(n))
                        .collect();
                    let cell = if in_band.is_empty() {
                        "—".into()
                    } else {
                        pct(&ci(&scores(&points, &in_band), gap))
                    };
                    let _ = write!(s, " {cell} |");
                } else {
                    s.push_str(" |");
                }
            }
            s.push('\n');
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::reproduce::metric::Metric;
    use crate::eval::sweep::CellResult;

    fn row(agent: Agent, density: usize, seed: u64, safe: f64) -> Row {
        Row {
            agent,
            condition: Condition::KcapSort,
            cell: CellResult {
                agent: agent.paper_name().into(),
                density,
                seed,
                episodes: Vec::new(),
                metrics: Metric::cell([safe, safe, 0.0, 100.0, 0.0, 0.5, 0.0], 100),
            },
        }
    }

    #[test]
    fn each_agent_gets_its_mean_iqm_and_gap_with_intervals() {
        let rows = [
            row(Agent::Orca, 11, 42, 0.9),
            row(Agent::Orca, 11, 9, 1.0),
            row(Agent::Orca, 21, 42, 0.5),
            row(Agent::Orca, 21, 9, 0.5),
        ];
        let md = intervals_markdown("throng's models", &rows);
        // N = 11: two seeds 0.9 and 1.0; N = 21: 0.5 twice; gap in 11–16: 1 − 0.95
        assert!(
            md.contains("| ORCA | mean | 95.0 [90.0, 100.0] | 50.0 [50.0, 50.0] | 5.0 [0.0, 10.0] | 50.0 [50.0, 50.0] |"),
            "{md}"
        );
        assert!(
            md.contains("| ORCA | IQM | 95.0 [90.0, 100.0] | 50.0 [50.0, 50.0] | | |"),
            "{md}"
        );
        assert!(!md.contains("PSS_Social"), "only evaluated agents: {md}");
        assert_eq!(intervals_markdown("none", &[]), "");
    }
}
