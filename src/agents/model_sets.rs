//! Where each agent's per-seed models are: throng's layout (`<dir>/<agent>/seed_<s>/`, a
//! checkpoint folder or a training run folder holding `best/` and `final/`) or the authors'
//! (`<dir>/runs_PSS_fix/<Agent>/seed_<s>/best_model.zip` + `best_vecnorm.pkl`, docs/reference-mode.md §13).

use super::seed_set::seed_model;
use crate::eval::reproduce::Agent;
use std::path::{Path, PathBuf};

/// A folder of models and how it is laid out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ModelSet {
    /// throng's layout (`assets/policies/`, or a folder of `throng train` runs).
    Throng(PathBuf),
    /// The authors' repository layout.
    Authors(PathBuf),
}

/// What a model set holds for one agent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Found {
    /// A model for every requested seed: `--policy` values, in seed order.
    All(Vec<String>),
    /// None at all (the agent is left out of the report, visibly).
    Absent(String),
}

impl ModelSet {
    /// The folder.
    pub fn dir(&self) -> &Path {
        match self {
            Self::Throng(d) | Self::Authors(d) => d,
        }
    }

    /// A short label for the report.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Throng(_) => "throng",
            Self::Authors(_) => "authors' checkpoints",
        }
    }

    /// The seed folder of `agent`'s seed `seed`.
    pub fn seed_dir(&self, agent: Agent, seed: u64) -> PathBuf {
        match self {
            Self::Throng(d) => d.join(agent.key()).join(format!("seed_{seed}")),
            Self::Authors(d) => d
                .join(agent.authors_runs())
                .join(agent.paper_name())
                .join(format!("seed_{seed}")),
        }
    }

    /// The model of one seed folder, if it holds one. A run folder gives its `best/` (the
    /// reference's rule, docs/reference-mode.md §12.1: best, falling back to final); the authors' folders give
    /// `best_model.zip`, falling back to `final_model.zip`.
    pub fn model_in(&self, seed_dir: &Path) -> Option<PathBuf> {
        match self {
            Self::Throng(_) => seed_model(seed_dir),
            Self::Authors(_) => [
                seed_dir.join("best_model.zip"),
                seed_dir.join("final_model.zip"),
            ]
            .into_iter()
            .find(|p| p.is_file()),
        }
    }

    /// The models of `agent` for `seeds`.
    ///
    /// # Errors
    /// Some seeds have a model and others do not: a half-present agent would make a row from
    /// fewer seeds than the paper's, so it is refused (the message names the missing folder).
    pub fn find(&self, agent: Agent, seeds: &[u64]) -> Result<Found, String> {
        let found: Vec<(u64, Option<PathBuf>)> = seeds
            .iter()
            .map(|&s| (s, self.model_in(&self.seed_dir(agent, s))))
            .collect();
        let missing: Vec<u64> = found
            .iter()
            .filter(|(_, p)| p.is_none())
            .map(|(s, _)| *s)
            .collect();
        if missing.len() == found.len() {
            let dir = self.seed_dir(agent, seeds.first().copied().unwrap_or(0));
            let parent = dir.parent().unwrap_or(&dir).to_path_buf();
            return Ok(Found::Absent(format!(
                "no {} model in {}",
                agent.paper_name(),
                parent.display()
            )));
        }
        if let Some(&s) = missing.first() {
            let dir = self.seed_dir(agent, s);
            let what = match self {
                Self::Throng(_) => {
                    "a checkpoint folder (checkpoint.toml) or a run folder with best/ or final/"
                }
                Self::Authors(_) => {
                    "best_model.zip or final_model.zip with its VecNormalize pickle"
                }
            };
            return Err(format!(
                "{}: seed {s} has no model: {} is not {what}; train it (see 'throng reproduce --plan') or pass --seeds without {s}",
                agent.paper_name(),
                dir.display()
            ));
        }
        Ok(Found::All(
            found
                .into_iter()
                .filter_map(|(_, p)| p.map(|p| p.display().to_string()))
                .collect(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checkpoint(dir: &Path) {
        std::fs::create_dir_all(dir).unwrap();
        std::fs::write(dir.join("checkpoint.toml"), "").unwrap();
    }

    #[test]
    fn seed_folders_run_folders_and_half_present_agents() {
        let root = std::env::temp_dir().join(format!("throng-models-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let set = ModelSet::Throng(root.clone());
        checkpoint(&root.join("baseline/seed_9"));
        checkpoint(&root.join("baseline/seed_10/best"));
        checkpoint(&root.join("baseline/seed_10/final"));
        checkpoint(&root.join("sarl/seed_9/final"));
        let Found::All(p) = set.find(Agent::Baseline, &[9, 10]).unwrap() else {
            panic!("both seeds are there")
        };
        assert!(
            p[0].ends_with("seed_9") && p[1].ends_with("seed_10/best"),
            "{p:?}"
        );
        assert!(matches!(
            set.find(Agent::PssOnly, &[9, 10]).unwrap(),
            Found::Absent(_)
        ));
        let e = set.find(Agent::Sarl, &[9, 10]).unwrap_err();
        assert!(e.contains("seed 10") && e.contains("sarl/seed_10"), "{e}");
        let authors = ModelSet::Authors(root.clone());
        let d = root.join("runs_PSS_baseline_v0/PSS_Only_V0/seed_42");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("final_model.zip"), "").unwrap();
        let Found::All(p) = authors.find(Agent::PssOnly, &[42]).unwrap() else {
            panic!("the final model is there")
        };
        assert!(p[0].ends_with("final_model.zip"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
