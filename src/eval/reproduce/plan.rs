//! `throng reproduce --plan`: the paper's training runs as independent jobs, one `throng train`
//! command per line, so they can run as a SLURM array or under GNU parallel and be collected
//! with `throng reproduce --models <runs>`.

use super::paper_agents::Agent;
use std::path::Path;

/// The learned agents, in the order the plan lists them.
pub const TRAINED: [Agent; 6] = [
    Agent::PssSocial,
    Agent::Sarl,
    Agent::DsRnn,
    Agent::LstmRl,
    Agent::Baseline,
    Agent::PssOnly,
];

/// A plan scaled down (`--timesteps`, `--n-envs`), e.g. to try the whole plan out in minutes;
/// the default is the paper's budget.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Budget {
    /// Each run's transitions (`throng train --timesteps`); the config's when `None`.
    pub timesteps: Option<u64>,
    /// Each run's parallel envs (`throng train --n-envs`, in place of DS-RNN's 32 too).
    pub n_envs: Option<usize>,
}

/// The `throng train` arguments of one run, its config read from `configs`; the output folder
/// is `<runs>/<agent>/seed_<s>`, the layout `--models` reads. DS-RNN's seeds 42, 123 and 456 ran
/// with 32 envs (docs/reference-mode.md §11.4) unless `budget` sets the envs.
pub fn train_command(
    agent: Agent,
    seed: u64,
    configs: &Path,
    runs: &Path,
    budget: &Budget,
) -> String {
    let out = runs.join(agent.key()).join(format!("seed_{seed}"));
    let config = configs.join(format!("{}.toml", agent.key()));
    let mut cmd = format!(
        "throng train --config {} --seed {seed} --out {}",
        config.display(),
        out.display()
    );
    if let Some(t) = budget.timesteps {
        cmd.push_str(&format!(" --timesteps {t}"));
    }
    match budget.n_envs {
        Some(n) => cmd.push_str(&format!(" --n-envs {n}")),
        None if agent == Agent::DsRnn && [42, 123, 456].contains(&seed) => {
            cmd.push_str(" --n-envs 32");
        }
        None => {}
    }
    cmd
}

/// Every run for `seeds`, agent-major.
pub fn plan(seeds: &[u64], configs: &Path, runs: &Path, budget: &Budget) -> Vec<String> {
    TRAINED
        .iter()
        .flat_map(|&a| {
            seeds
                .iter()
                .map(move |&s| train_command(a, s, configs, runs, budget))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_plan(seeds: &[u64]) -> Vec<String> {
        plan(
            seeds,
            Path::new("assets/configs"),
            Path::new("runs"),
            &Budget::default(),
        )
    }

    #[test]
    fn one_line_per_agent_and_seed_in_the_models_layout() {
        let p = paper_plan(&[9, 42]);
        assert_eq!(p.len(), 12);
        assert_eq!(
            p[0],
            "throng train --config assets/configs/pss_social.toml --seed 9 --out runs/pss_social/seed_9"
        );
        assert!(
            p.iter()
                .any(|l| l.contains("ds_rnn.toml --seed 42") && l.ends_with("--n-envs 32"))
        );
        assert!(
            p.iter()
                .any(|l| l.contains("ds_rnn.toml --seed 9") && !l.contains("--n-envs"))
        );
    }

    #[test]
    fn a_budget_sets_every_runs_steps_and_envs_ds_rnn_included() {
        let budget = Budget {
            timesteps: Some(8192),
            n_envs: Some(2),
        };
        let p = plan(
            &[42],
            Path::new("/repo/assets/configs"),
            Path::new("/r"),
            &budget,
        );
        assert_eq!(p.len(), 6);
        assert!(
            p.iter().all(|l| l.ends_with(" --timesteps 8192 --n-envs 2")
                && l.matches("--n-envs").count() == 1),
            "{p:?}"
        );
        assert_eq!(
            p[2],
            "throng train --config /repo/assets/configs/ds_rnn.toml --seed 42 --out /r/ds_rnn/seed_42 --timesteps 8192 --n-envs 2"
        );
    }
}
