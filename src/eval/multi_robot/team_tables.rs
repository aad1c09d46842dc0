//! A several-robot evaluation's outputs: `multi_robot_episodes.csv` (one row per robot and
//! episode), `multi_robot_summary.csv` (per policy and density: per-robot rates and the
//! team's) and `multi_robot_summary.md`.

use super::team_episode::RobotEpisode;
use super::team_sweep::TeamCell;
use crate::env::Outcome;
use std::fmt::Write as _;
use std::path::Path;

/// Per policy and density, over every seed and episode.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamSummaryRow {
    /// CSV agent name.
    pub agent: String,
    /// Robots, K.
    pub robots: usize,
    /// Pedestrians.
    pub density: usize,
    /// Team episodes.
    pub episodes: usize,
    /// Robot episodes that reached the goal (with or without contact), fraction.
    pub robot_success: f64,
    /// Robot episodes that reached the goal without any contact, fraction.
    pub robot_safe_success: f64,
    /// Robot episodes with at least one pedestrian contact, fraction.
    pub robot_ped_collision: f64,
    /// Robot episodes with at least one robot contact, fraction.
    pub robot_robot_collision: f64,
    /// Team episodes in which every robot reached its goal without contact, fraction.
    pub team_success: f64,
}

/// The summary rows, one per (policy, density) in the order the cells came.
pub fn team_summary(cells: &[TeamCell]) -> Vec<TeamSummaryRow> {
    let mut rows: Vec<TeamSummaryRow> = Vec::new();
    let mut keys: Vec<(String, usize)> = Vec::new();
    for c in cells {
        let key = (c.agent.clone(), c.density);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    for (agent, density) in keys {
        let eps: Vec<_> = cells
            .iter()
            .filter(|c| c.agent == agent && c.density == density)
            .flat_map(|c| c.episodes.iter())
            .collect();
        let robots = cells
            .iter()
            .find(|c| c.agent == agent)
            .map_or(1, |c| c.robots);
        let per_robot: Vec<_> = eps.iter().flat_map(|e| e.robots.iter()).collect();
        let frac = |n: usize, of: usize| if of == 0 { 0.0 } else { n as f64 / of as f64 };
        let count = |f: &dyn Fn(&RobotEpisode) -> bool| {
            frac(per_robot.iter().filter(|r| f(r)).count(), per_robot.len())
        };
        rows.push(TeamSummaryRow {
            agent,
            robots,
            density,
            episodes: eps.len(),
            robot_success: count(&|r| {
                matches!(
                    r.outcome,
                    Outcome::SafeSuccess | Outcome::SuccessWithCollision
                )
            }),
            robot_safe_success: count(&|r| r.outcome == Outcome::SafeSuccess),
            robot_ped_collision: count(&|r| r.ped_collisions > 0),
            robot_robot_collision: count(&|r| r.robot_collisions > 0),
            team_success: frac(eps.iter().filter(|e| e.team_success()).count(), eps.len()),
        });
    }
    rows
}

/// The per-episode CSV text.
pub fn episodes_csv(cells: &[TeamCell]) -> String {
    let mut s = String::from(
        "agent,robots,density,seed,episode,robot,outcome,steps,ped_collisions,robot_collisions,team_success\n",
    );
    for c in cells {
        for e in &c.episodes {
            for r in &e.robots {
                let _ = writeln!(
                    s,
                    "{},{},{},{},{},{},{},{},{},{},{}",
                    c.agent,
                    c.robots,
                    c.density,
                    c.seed,
                    e.episode,
                    r.robot,
                    r.outcome.name(),
                    r.steps,
                    r.ped_collisions,
                    r.robot_collisions,
                    e.team_success()
                );
            }
        }
    }
    s
}

/// The summary CSV text.
pub fn summary_csv(rows: &[TeamSummaryRow]) -> String {
    let mut s = String::from(
        "agent,robots,density,episodes,robot_success,robot_safe_success,robot_ped_collision,robot_robot_collision,team_success\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{:.4},{:.4},{:.4},{:.4},{:.4}",
            r.agent,
            r.robots,
            r.density,
            r.episodes,
            r.robot_success,
            r.robot_safe_success,
            r.robot_ped_collision,
            r.robot_robot_collision,
            r.team_success
        );
    }
    s
}

/// The markdown summary: one table, rates in %.
pub fn summary_markdown(rows: &[TeamSummaryRow], header: &str) -> String {
    let mut s = format!(
        "{header}\n\n## Several robots — per-robot and team rates (%)\n\n| agent | K | N | episodes | robot success | robot safe success | robot–pedestrian collision | robot–robot collision | team success |\n|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            r.agent,
            r.robots,
            r.density,
            r.episodes,
            100.0 * r.robot_success,
            100.0 * r.robot_safe_success,
            100.0 * r.robot_ped_collision,
            100.0 * r.robot_robot_collision,
            100.0 * r.team_success
        );
    }
    s.push_str(
        "\nTeam success: every robot of the episode reached its goal without any pedestrian or robot contact.\n",
    );
    s
}

/// Writes the three files into `out`; returns the markdown summary.
///
/// # Errors
/// A file that cannot be written.
pub fn write_team_tables(out: &Path, cells: &[TeamCell], header: &str) -> std::io::Result<String> {
    let rows = team_summary(cells);
    let md = summary_markdown(&rows, header);
    for (name, text) in [
        ("multi_robot_episodes.csv", episodes_csv(cells)),
        ("multi_robot_summary.csv", summary_csv(&rows)),
        ("multi_robot_summary.md", md.clone()),
    ] {
        let path = out.join(name);
        let tmp = out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, &path)?;
    }
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::super::team_episode::TeamEpisode;
    use super::*;

    fn robot(robot: usize, outcome: Outcome, peds: usize, robots: usize) -> RobotEpisode {
        RobotEpisode {
            robot,
            outcome,
            steps: 50,
            ped_collisions: peds,
            robot_collisions: robots,
        }
    }

    #[test]
    fn team_success_needs_every_robot_safe_at_its_goal() {
        let safe = TeamEpisode {
            episode: 0,
            robots: vec![
                robot(0, Outcome::SafeSuccess, 0, 0),
                robot(1, Outcome::SafeSuccess, 0, 0),
            ],
        };
        let bumped = TeamEpisode {
            episode: 1,
            robots: vec![
                robot(0, Outcome::SafeSuccess, 0, 0),
                robot(1, Outcome::SuccessWithCollision, 0, 2),
            ],
        };
        assert!(safe.team_success());
        assert!(!bumped.team_success());
        assert_eq!(bumped.first_failure().map(|r| r.robot), Some(1));
        let cells = vec![TeamCell {
            agent: "ORCA".into(),
            robots: 2,
            density: 5,
            seed: 42,
            episodes: vec![safe, bumped],
        }];
        let rows = team_summary(&cells);
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!(r.episodes, 2);
        assert_eq!(r.team_success, 0.5);
        assert_eq!(r.robot_success, 1.0);
        assert_eq!(r.robot_safe_success, 0.75);
        assert_eq!(r.robot_robot_collision, 0.25);
        assert_eq!(r.robot_ped_collision, 0.0);
        let csv = episodes_csv(&cells);
        assert_eq!(csv.lines().count(), 5);
        assert!(csv.contains("ORCA,2,5,42,1,1,success_with_collision,50,0,2,false"));
    }
}
