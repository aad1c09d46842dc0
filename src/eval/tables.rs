//! `summary.md`: mean ± sample std over seeds per policy × density with the 95 % bootstrap
//! interval of the mean, laid out like the paper's Table II, plus collisions, freezing and the
//! other metrics, then the social-navigation metrics' per-seed means.

use super::metrics::CellMetrics;
use super::social_summary::{SOCIAL_COLUMNS, episode_mean};
use super::statistics::{BOOTSTRAP_SEED, Scores, interval};
use super::sweep::CellResult;
use rayon::prelude::*;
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

/// One table cell: `mean ± std [low, high]` of `xs` (the values over seeds), the interval the
/// 95 % stratified-bootstrap percentile interval of the mean over seeds (runs = seeds, one
/// task), `resamples` resamples from [`BOOTSTRAP_SEED`]; `—` without values.
fn interval_cell(xs: &[f64], decimals: usize, resamples: usize) -> String {
    if xs.is_empty() {
        return "—".into();
    }
    let (m, sd) = mean_std(xs);
    // the mean of the one task's runs: `mean_of_task_means` without its vector of task means
    let mean = |s: &Scores| s.tasks[0].iter().sum::<f64>() / s.tasks[0].len() as f64;
    let iv = interval(
        &Scores {
            tasks: vec![xs.to_vec()],
        },
        mean,
        resamples,
        BOOTSTRAP_SEED,
    );
    let d = decimals;
    format!("{m:.d$} ± {sd:.d$} [{:.d$}, {:.d$}]", iv.low, iv.high)
}

/// The heading of the obstacle-contact table (scenario files with obstacles only).
pub const OBSTACLE_HEADING: &str =
    "## Obstacle contacts per episode (contact-steps with an obstacle; not in the rows above)";

/// The rows, columns and resamples of the summary's tables.
struct Grid<'a> {
    agents: &'a [String],
    densities: &'a [usize],
    resamples: usize,
}

/// A table of agents × densities under `heading`, whose cells come from `values(agent,
/// density)` (one value per seed, already scaled), appended to `s`.
fn write_table(
    s: &mut String,
    grid: &Grid,
    heading: &str,
    values: impl Fn(&str, usize) -> Vec<f64> + Sync,
    decimals: usize,
) {
    // every cell's interval has its own seeded stream: computed in parallel, same text
    let keys: Vec<(&str, usize)> = grid
        .agents
        .iter()
        .flat_map(|a| grid.densities.iter().map(move |&n| (a.as_str(), n)))
        .collect();
    let texts: Vec<String> = keys
        .par_iter()
        .map(|&(a, n)| interval_cell(&values(a, n), decimals, grid.resamples))
        .collect();
    let mut texts = texts.into_iter();
    let _ = writeln!(s, "{heading}\n");
    let _ = write!(s, "| agent |");
    for n in grid.densities {
        let _ = write!(s, " N={n} |");
    }
    let _ = write!(s, "\n|---|");
    for _ in grid.densities {
        let _ = write!(s, "---|");
    }
    s.push('\n');
    for a in grid.agents {
        let _ = write!(s, "| {a} |");
        for cell in texts.by_ref().take(grid.densities.len()) {
            let _ = write!(s, " {cell} |");
        }
        s.push('\n');
    }
    s.push('\n');
}

/// The markdown summary: the paper's metrics, then the per-seed means of the
/// social-navigation metrics ([`SOCIAL_COLUMNS`]), each cell `mean ± std [95 % interval]` over
/// seeds with `resamples` bootstrap resamples
/// ([`BOOTSTRAP_RESAMPLES`](super::statistics::BOOTSTRAP_RESAMPLES) in `throng eval`).
pub fn summary_markdown(cells: &[CellResult], header: &str, resamples: usize) -> String {
    let (agents, densities) = axes(cells);
    let seeds = cells
        .iter()
        .filter(|c| Some(&c.agent) == agents.first() && Some(&c.density) == densities.first())
        .count();
    let grid = Grid {
        agents: &agents,
        densities: &densities,
        resamples,
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Evaluation summary\n\n{header}\n\nCells: mean ± sample std (ddof = 1) over {seeds} \
         seeds, then the 95 % stratified-bootstrap interval of the mean [low, high] ({resamples} \
         resamples, seed {BOOTSTRAP_SEED}; runs = seeds; docs/evaluation.md).\n"
    );
    for col in &TABLES {
        let values = |a: &str, n: usize| -> Vec<f64> {
            over_seeds(cells, a, n, col.get)
                .into_iter()
                .map(|x| x * col.scale)
                .collect()
        };
        let heading = format!("## {}", col.title);
        write_table(&mut s, &grid, &heading, values, col.decimals);
    }
    // a scenario file with obstacles: contacts with them, which the pedestrian rows leave out
    if cells
        .iter()
        .flat_map(|c| &c.episodes)
        .any(|e| e.obstacle_collisions > 0 || e.min_obstacle_clearance.is_finite())
    {
        let values = |a: &str, n: usize| -> Vec<f64> {
            cells
                .iter()
                .filter(|c| c.agent == a && c.density == n)
                .map(|c| {
                    let k = c.episodes.len().max(1) as f64;
                    c.episodes
                        .iter()
                        .map(|e| e.obstacle_collisions as f64)
                        .sum::<f64>()
                        / k
                })
                .collect()
        };
        write_table(&mut s, &grid, OBSTACLE_HEADING, values, 2);
    }
    let _ = writeln!(
        s,
        "## Social-navigation metrics\n\nPer seed: the mean over its episodes where the metric \
         is defined (`social.csv`; docs/evaluation.md); a seed where no episode defines it is \
         left out of its cell.\n"
    );
    for col in &SOCIAL_COLUMNS {
        let values = |a: &str, n: usize| -> Vec<f64> {
            cells
                .iter()
                .filter(|c| c.agent == a && c.density == n)
                .filter_map(|c| episode_mean(&c.episodes, col.get))
                .map(|x| x * col.scale)
                .collect()
        };
        // the counterfactual columns are only measured with --counterfactual
        if cells
            .iter()
            .all(|c| episode_mean(&c.episodes, col.get).is_none())
        {
            continue;
        }
        let heading = format!("### {} (`{}`)", col.title, col.name);
        write_table(&mut s, &grid, &heading, values, col.decimals);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::metrics::EpisodeRecord;
    use crate::eval::metrics::EpisodeRecorder;
    use crate::eval::reproduce::metric::Metric;
    use glam::Vec2;

    #[test]
    fn sample_std_matches_hand_computation() {
        let (m, s) = mean_std(&[0.95, 0.98, 0.91, 0.97, 0.97]);
        assert!((m - 0.956).abs() < 1e-12);
        // deviations −0.006, 0.024, −0.046, 0.014, 0.014 → Σ² = 0.00312, /4 → 0.00078
        assert!((s - 0.00078f64.sqrt()).abs() < 1e-12);
        assert_eq!(mean_std(&[3.0]), (3.0, 0.0));
    }

    fn cell(agent: &str, seed: u64, safe: f64, episodes: Vec<EpisodeRecord>) -> CellResult {
        CellResult {
            agent: agent.into(),
            density: 11,
            seed,
            episodes,
            metrics: Metric::cell([safe, safe, 0.0, 100.0, 0.0, 0.5, 0.0], 100),
        }
    }

    fn ep(ttc: Option<f64>) -> EpisodeRecord {
        let mut e = EpisodeRecorder::new(0, Vec2::ZERO, Vec2::X).finish();
        e.social.min_ttc = ttc;
        e
    }

    #[test]
    fn obstacle_contacts_get_their_table_only_where_there_are_obstacles() {
        let plain = [cell("ORCA", 9, 0.9, vec![ep(None)])];
        assert!(!summary_markdown(&plain, "h", 100).contains(OBSTACLE_HEADING));
        let mut hit = ep(None);
        hit.obstacle_collisions = 4;
        hit.min_obstacle_clearance = -0.1;
        let mut clear = ep(None);
        clear.min_obstacle_clearance = 0.5;
        let cells = [cell("ORCA", 9, 0.9, vec![hit, clear])];
        let md = summary_markdown(&cells, "h", 100);
        let table = md.split(OBSTACLE_HEADING).nth(1).unwrap();
        // 4 contact-steps over 2 episodes
        assert!(table.contains("| ORCA | 2.00 ± 0.00"), "{md}");
    }

    #[test]
    fn cells_carry_the_bootstrap_interval_and_the_social_means() {
        // the one-task mean is rliable's mean of task means, to the bit
        let xs = [0.93, 0.97, 0.91, 0.99, 0.9];
        let got = interval_cell(&xs, 6, 3000);
        let iv = interval(
            &Scores {
                tasks: vec![xs.to_vec()],
            },
            crate::eval::statistics::mean_of_task_means,
            3000,
            BOOTSTRAP_SEED,
        );
        assert!(
            got.ends_with(&format!("[{:.6}, {:.6}]", iv.low, iv.high)),
            "{got}"
        );
        // two seeds at 90 % and 80 %: mean 85, std √50 = 7.07; a resample's mean is 80, 85 or
        // 90 (with chances ¼, ½, ¼), so the 2.5 % and 97.5 % points are 80 and 90
        let cells = [
            cell("ORCA", 9, 0.9, vec![ep(Some(1.0)), ep(Some(2.0)), ep(None)]),
            cell("ORCA", 10, 0.8, vec![ep(Some(3.0))]),
            cell("SFM", 9, 0.5, vec![ep(None)]),
        ];
        let md = summary_markdown(&cells, "h", 2000);
        assert!(md.contains("| ORCA | 85.0 ± 7.1 [80.0, 90.0] |"), "{md}");
        // min TTC per seed: 1.5 (the episode without a course left out) and 3.0; the SFM seed
        // has none, so its cell is empty
        let ttc = md.split("(`min_ttc`)").nth(1).unwrap();
        let ttc = ttc.split("###").next().unwrap();
        assert!(
            ttc.contains("| ORCA | 2.250 ± 1.061 [1.500, 3.000] |"),
            "{ttc}"
        );
        assert!(ttc.contains("| SFM | — |"), "{ttc}");
        // a single seed: no spread
        assert!(md.contains("| SFM | 50.0 ± 0.0 [50.0, 50.0] |"), "{md}");
    }
}
