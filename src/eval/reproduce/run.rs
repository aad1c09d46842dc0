//! Evaluating every agent × seed × condition × density cell of the three tables at once, in
//! parallel (each cell is independent and seeded, so results do not depend on the thread count).

use super::paper_agents::{Agent, Condition, Table};
use crate::eval::error::EvalError;
use crate::eval::policy::PolicySpec;
use crate::eval::sweep::run_cell;
use crate::eval::sweep::{CellResult, SweepConfig};
use rayon::prelude::*;

/// One agent's policy for one model seed (`None`: an analytic agent, run on every seed).
pub struct Entry {
    /// The agent.
    pub agent: Agent,
    /// The model's training seed; it is evaluated on that layout seed only (docs/reference-mode.md §12.1).
    pub model_seed: Option<u64>,
    /// The policy.
    pub spec: Box<dyn PolicySpec>,
}

/// What to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub struct Protocol {
    /// Pedestrian counts (the paper: 11, 13, …, 23).
    pub densities: Vec<usize>,
    /// Seeds (the paper's five).
    pub seeds: Vec<u64>,
    /// Episodes per cell (the paper: 100).
    pub episodes: usize,
}

impl Default for Protocol {
    fn default() -> Self {
        Self {
            densities: vec![11, 13, 15, 17, 19, 21, 23],
            seeds: crate::eval::sweep::PAPER_SEEDS.to_vec(),
            episodes: 100,
        }
    }
}

/// One evaluated cell.
#[derive(Clone, Debug)]
pub struct Row {
    /// The agent.
    pub agent: Agent,
    /// The observation condition.
    pub condition: Condition,
    /// The cell (its `seed` is the layout seed = the model seed for learned agents).
    pub cell: CellResult,
}

/// The conditions an agent is evaluated under: the paper's observation, and T9's other three
/// for the agents of the K-cap ablation.
pub fn conditions_of(agent: Agent) -> Vec<Condition> {
    if Table::KcapAblation.agents().contains(&agent) {
        Condition::ALL.to_vec()
    } else {
        vec![Condition::KcapSort]
    }
}

/// The cells to run: (entry, condition, density, layout seed), the slowest agents first so the
/// parallel tail is short.
pub fn cells(entries: &[Entry], p: &Protocol) -> Vec<(usize, Condition, usize, u64)> {
    let mut out = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        let seeds = match e.model_seed {
            Some(s) => vec![s],
            None => p.seeds.clone(),
        };
        for c in conditions_of(e.agent) {
            for &n in &p.densities {
                for &s in &seeds {
                    out.push((i, c, n, s));
                }
            }
        }
    }
    // NOTE: a stable sort on a cost rank; the result order is restored by the caller's key.
    out.sort_by_key(|&(i, ..)| cost_rank(entries[i].agent));
    out
}

/// Slower agents first: attention and recurrent networks, then the long-episode SFM.
fn cost_rank(a: Agent) -> u8 {
    match a {
        Agent::Sarl | Agent::DsRnn | Agent::LstmRl => 0,
        Agent::Sfm => 1,
        _ => 2,
    }
}

/// Runs every cell; `progress` is called once per episode.
///
/// # Errors
/// A density the environment rejects (checked before any work).
pub fn run_all(
    entries: &[Entry],
    p: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Row>, EvalError> {
    let sweep = |c: Condition| SweepConfig {
        densities: p.densities.clone(),
        seeds: p.seeds.clone(),
        episodes: p.episodes,
        obs: c.obs(),
        ..SweepConfig::default()
    };
    for c in Condition::ALL {
        sweep(c).validate()?;
    }
    let jobs = cells(entries, p);
    jobs.par_iter()
        .map(|&(i, c, n, s)| {
            let e = &entries[i];
            run_cell(e.spec.as_ref(), &sweep(c), n, s, progress).map(|cell| Row {
                agent: e.agent,
                condition: c,
                cell,
            })
        })
        .collect()
}

/// The densities present in `rows`, ascending.
pub fn densities(rows: &[Row]) -> Vec<usize> {
    let mut d: Vec<usize> = rows.iter().map(|r| r.cell.density).collect();
    d.sort_unstable();
    d.dedup();
    d
}

/// Total episodes [`run_all`] will run.
pub fn episode_count(entries: &[Entry], p: &Protocol) -> usize {
    cells(entries, p).len() * p.episodes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::baselines::{Baseline, BaselineSpec};

    #[test]
    fn cells_cover_each_agents_conditions_and_seeds() {
        let entries = vec![
            Entry {
                agent: Agent::Orca,
                model_seed: None,
                spec: Box::new(BaselineSpec::new(Baseline::Orca)),
            },
            Entry {
                agent: Agent::PssSocial,
                model_seed: Some(42),
                spec: Box::new(BaselineSpec::new(Baseline::Sfm)),
            },
        ];
        let p = Protocol {
            densities: vec![11, 21],
            seeds: vec![9, 42],
            episodes: 2,
        };
        let c = cells(&entries, &p);
        // ORCA: 1 condition × 2 densities × 2 seeds; PSS_Social: 4 conditions × 2 × its own seed
        assert_eq!(c.len(), 4 + 8);
        assert!(c.iter().filter(|j| j.0 == 1).all(|j| j.3 == 42));
        let rows = run_all(&entries, &p, &|| {}).unwrap();
        assert_eq!(rows.len(), 12);
        assert_eq!(episode_count(&entries, &p), 24);
        assert!(rows.iter().all(|r| r.cell.metrics.num_episodes == 2));
    }
}
