//! Evaluation of several robots in one crowd (docs/multi-robot.md): every robot driven by its
//! own instance of one policy, per-robot outcomes and the team's (every robot safe and at its
//! goal), their CSVs and summary.
//!
//! Where things are: [`team_episode`] (one episode of K robots and how each ended),
//! [`team_sweep`] (the cells of densities × seeds, in parallel), [`team_tables`] (the CSVs and
//! the markdown summary).

pub mod team_episode;
pub mod team_sweep;
pub mod team_tables;

pub use team_episode::{
    RobotEpisode, TeamEpisode, TeamWatcher, run_team_episodes, run_team_episodes_watched,
};
pub use team_sweep::{TeamCell, run_team_sweep};
pub use team_tables::{TeamSummaryRow, team_summary, write_team_tables};
