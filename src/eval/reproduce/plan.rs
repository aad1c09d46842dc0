//! `throng reproduce --plan`: the paper's training runs as independent jobs, one `throng train`
//! command per line, so they can run as a SLURM array or under GNU parallel and be collected
//! with `throng reproduce --models <runs>`.

use super::agents::Agent;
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

/// The `throng train` arguments of one run; the output folder is `<runs>/<agent>/seed_<s>`, the
/// layout `--models` reads. DS-RNN's seeds 42, 123 and 456 ran with 32 envs (docs/reference-mode.md §11.4).
pub fn train_command(agent: Agent, seed: u64, runs: &Path) -> String {
    let out = runs.join(agent.key()).join(format!("seed_{seed}"));
    let mut cmd = format!(
        "throng train --config assets/configs/{}.toml --seed {seed} --out {}",
        agent.key(),
        out.display()
    );
    if agent == Agent::DsRnn && [42, 123, 456].contains(&seed) {
        cmd.push_str(" --n-envs 32");
    }
    cmd
}

/// Every run for `seeds`, agent-major.
pub fn plan(seeds: &[u64], runs: &Path) -> Vec<String> {
    TRAINED
        .iter()
        .flat_map(|&a| seeds.iter().map(move |&s| train_command(a, s, runs)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_per_agent_and_seed_in_the_models_layout() {
        let p = plan(&[9, 42], Path::new("runs"));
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
}
