//! `summary.md`: mean ± sample std over seeds per policy × density, laid out like the paper's
//! Table II, plus collisions, freezing and the other metrics.

use super::metrics::CellMetrics;
use super::sweep::CellResult;
use std::fmt::Write;

/// Mean and sample standard deviation (ddof = 1; 0 for a single value).
pub fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, var.sqrt())
}

/// One metric to tabulate: title, accessor, scale and decimals.
struct Column {
    title: &'static str,
    get: fn(&CellMetrics) -> f64,
    scale: f64,
    decimals: usize,
}

const TABLES: [Column; 7] = [
    Column {
        title: "Safe success % (goal reached, no contact) — the paper's Table II",
        get: |m| m.safe_success_rate,
        scale: 100.0,
        decimals: 1,
    },
    Column {
        title: "Success % (goal reached)",
        get: |m| m.success_rate,
        scale: 100.0,
        decimals: 1,
    },
    Column {
        title: "Collisions per episode (contact-steps × pedestrians)",
        get: |m| m.collision_per_episode,
        scale: 1.0,
        decimals: 2,
    },
    Column {
        title: "Freezing rate % of steps",
        get: |m| m.freezing_rate,
        scale: 100.0,
        decimals: 2,
    },
    Column {
        title: "Episode length (steps)",
        get: |m| m.avg_episode_length,
        scale: 1.0,
        decimals: 1,
    },
    Column {
        title: "Jerk (mean |a_t − a_{t−1}| over 5 dims)",
        get: |m| m.avg_jerk,
        scale: 1.0,
        decimals: 3,
    },
    Column {
        title: "Minimum centre distance (m)",
        get: |m| m.avg_min_dist,
        scale: 1.0,
        decimals: 3,
    },
];

/// Agents and densities in first-seen order.
pub fn axes(cells: &[CellResult]) -> (Vec<String>, Vec<usize>) {
    let mut agents: Vec<String> = Vec::new();
    let mut densities: Vec<usize> = Vec::new();
    for c in cells {
        if !agents.contains(&c.agent) {
            agents.push(c.agent.clone());
        }
        if !densities.contains(&c.density) {
            densities.push(c.density);
        }
    }
    (agents, densities)
}

/// Values of `get` over seeds for one (agent, density).
pub fn over_seeds(
    cells: &[CellResult],
    agent: &str,
    density: usize,
    get: fn(&CellMetrics) -> f64,
) -> Vec<f64> {
    cells
        .iter()
        .filter(|c| c.agent == agent && c.density == density)
        .map(|c| get(&c.metrics))
        .collect()
}

/// The markdown summary.
pub fn summary_markdown(cells: &[CellResult], header: &str) -> String {
    let (agents, densities) = axes(cells);
    let seeds = cells
        .iter()
        .filter(|c| Some(&c.agent) == agents.first() && Some(&c.density) == densities.first())
        .count();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Evaluation summary\n\n{header}\n\nCells: mean ± sample std (ddof = 1) over {seeds} seeds.\n"
    );
    for col in &TABLES {
        let _ = writeln!(s, "## {}\n", col.title);
        let _ = write!(s, "| agent |");
        for n in &densities {
            let _ = write!(s, " N={n} |");
        }
        let _ = write!(s, "\n|---|");
        for _ in &densities {
            let _ = write!(s, "---|");
        }
        s.push('\n');
        for a in &agents {
            let _ = write!(s, "| {a} |");
            for &n in &densities {
                let xs: Vec<f64> = over_seeds(cells, a, n, col.get)
                    .into_iter()
                    .map(|x| x * col.scale)
                    .collect();
                let (m, sd) = mean_std(&xs);
                let _ = write!(s, " {m:.d$} ± {sd:.d$} |", d = col.decimals);
            }
            s.push('\n');
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_std_matches_hand_computation() {
        let (m, s) = mean_std(&[0.95, 0.98, 0.91, 0.97, 0.97]);
        assert!((m - 0.956).abs() < 1e-12);
        // deviations −0.006, 0.024, −0.046, 0.014, 0.014 → Σ² = 0.00312, /4 → 0.00078
        assert!((s - 0.00078f64.sqrt()).abs() < 1e-12);
        assert_eq!(mean_std(&[3.0]), (3.0, 0.0));
    }
}
