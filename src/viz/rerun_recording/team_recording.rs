//! A several-robot episode as a Rerun recording (docs/multi-robot.md): every robot with its own
//! colour, body, goal, trail and proxemic zones under `world/robots/{k}`, the pedestrians, and
//! an event for each robot's end naming the robot and its outcome.

use super::chunk_sink::ChunkSink;
use super::entity_paths as paths;
use super::error::RecordingError;
use crate::env::{MultiCrowdEnv, MultiStep};
use crate::eval::multi_robot::TeamEpisode;
use rerun::components::Color;
use rerun::log::TimeColumn;
use rerun::{Ellipses2D, LineStrips2D, Points2D, TextDocument, TextLog, Transform3D};

/// One colour per robot (robot 0 the single robot's blue).
pub const TEAM_COLORS: [(u8, u8, u8); 8] = [
    (50, 130, 255),
    (235, 90, 70),
    (70, 190, 90),
    (190, 110, 230),
    (240, 170, 40),
    (40, 200, 200),
    (230, 100, 170),
    (140, 140, 60),
];

fn color(k: usize) -> Color {
    let (r, g, b) = TEAM_COLORS[k % TEAM_COLORS.len()];
    Color::from_rgb(r, g, b)
}

/// What one frame shows: each robot's position while it is in the episode, the active
/// pedestrians.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TeamFrame {
    /// Per robot, `None` once it has finished.
    pub robots: Vec<Option<[f32; 2]>>,
    /// Active pedestrians' positions.
    pub peds: Vec<[f32; 2]>,
}

/// One several-robot episode, frame by frame (0 = the state after reset).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TeamRecording {
    /// The recording's name (its file stem).
    pub name: String,
    /// Header lines of the summary (policy, K, N, seed, episode).
    pub title: String,
    /// Each robot's goal, m.
    pub goals: Vec<[f32; 2]>,
    /// The frames.
    pub frames: Vec<TeamFrame>,
    /// Step length, s.
    pub dt: f64,
    /// Robot radius, m.
    pub radius: f32,
}

impl TeamRecording {
    /// Starts a recording at the state after reset.
    pub fn start(name: String, title: String, env: &MultiCrowdEnv) -> Self {
        let k = env.robots();
        let dt = env
            .world()
            .get_resource::<crate::sim::resources::WorldParams>()
            .map_or(0.1, |p| p.dt);
        let mut rec = Self {
            name,
            title,
            goals: (0..k).map(|r| env.body(r).goal.to_array()).collect(),
            frames: Vec::new(),
            dt,
            radius: env.body(0).radius,
        };
        rec.frames.push(TeamFrame {
            robots: (0..k).map(|r| Some(env.body(r).pos.to_array())).collect(),
            peds: active_peds(env),
        });
        rec
    }

    /// Adds the frame after `step` (a robot that finished there is shown where it ended).
    pub fn push(&mut self, env: &MultiCrowdEnv, step: &MultiStep) {
        let mut robots = vec![None; env.robots()];
        for r in &step.robots {
            robots[r.robot] = Some(r.pos.to_array());
        }
        self.frames.push(TeamFrame {
            robots,
            peds: active_peds(env),
        });
    }

    fn times(&self, steps: impl Iterator<Item = usize> + Clone) -> [TimeColumn; 2] {
        let dt = self.dt;
        [
            TimeColumn::new_sequence(paths::STEP, steps.clone().map(|t| t as i64)),
            TimeColumn::new_duration_secs(paths::SIM_TIME, steps.map(move |t| t as f64 * dt)),
        ]
    }

    /// The `.rrd` bytes; `ended` (the episode's result) adds the end events and the summary.
    ///
    /// # Errors
    /// A malformed chunk (a bug).
    pub fn encode(&self, ended: &TeamEpisode) -> Result<Vec<u8>, RecordingError> {
        let mut out = ChunkSink::new(&self.name);
        out.log_static(paths::WORLD, &Transform3D::from_scale([1.0, -1.0, 1.0]))?;
        let mut summary = format!(
            "{}\n\n| robot | colour | outcome | steps | pedestrian contacts | robot contacts |\n|---|---|---|---|---|---|\n",
            self.title
        );
        for r in &ended.robots {
            let (cr, cg, cb) = TEAM_COLORS[r.robot % TEAM_COLORS.len()];
            summary.push_str(&format!(
                "| robot_{} | #{cr:02x}{cg:02x}{cb:02x} | {} | {} | {} | {} |\n",
                r.robot,
                r.outcome.name(),
                r.steps,
                r.ped_collisions,
                r.robot_collisions
            ));
        }
        summary.push_str(&format!(
            "\nTeam success: {}.\n",
            if ended.team_success() { "yes" } else { "no" }
        ));
        out.log_static(
            paths::EPISODE_SUMMARY,
            &TextDocument::from_markdown(summary),
        )?;
        let n = self.frames.len();
        for (k, goal) in self.goals.iter().enumerate() {
            out.log_static(
                paths::team_robot(k, "goal"),
                &Points2D::new([*goal])
                    .with_colors([color(k)])
                    .with_radii([0.05])
                    .with_labels([format!("goal {k}")]),
            )?;
            let shown: Vec<usize> = (0..n)
                .filter(|&t| self.frames[t].robots[k].is_some())
                .collect();
            let pos = |t: usize| self.frames[t].robots[k].unwrap_or_default();
            out.send_columns(
                paths::team_robot(k, "body"),
                self.times(shown.iter().copied()),
                Points2D::update_fields()
                    .with_positions(shown.iter().map(|&t| pos(t)))
                    .with_colors(shown.iter().map(|_| color(k)))
                    .with_radii(shown.iter().map(|_| self.radius))
                    .with_labels(shown.iter().map(|_| format!("robot_{k}")))
                    .columns(shown.iter().map(|_| 1usize))?,
            )?;
            // intimate and personal zones (0.3 m, 0.5 m), as the single robot's
            let zones = [0.3f32, 0.5];
            out.send_columns(
                paths::team_robot(k, "zones"),
                self.times(shown.iter().copied()),
                Ellipses2D::update_fields()
                    .with_centers(shown.iter().flat_map(|&t| zones.map(|_| pos(t))))
                    .with_half_sizes(shown.iter().flat_map(|_| zones.map(|r| (r, r))))
                    .with_colors(shown.iter().flat_map(|_| zones.map(|_| color(k))))
                    .with_line_radii(shown.iter().flat_map(|_| zones.map(|_| 0.004)))
                    .columns(shown.iter().map(|_| zones.len()))?,
            )?;
            out.send_columns(
                paths::team_robot(k, "trail"),
                self.times(shown.iter().copied()),
                LineStrips2D::update_fields()
                    .with_strips(shown.iter().map(|&t| {
                        shown
                            .iter()
                            .take_while(|&&u| u <= t)
                            .map(|&u| pos(u))
                            .collect::<Vec<_>>()
                    }))
                    .with_colors(shown.iter().map(|_| color(k)))
                    .with_radii(shown.iter().map(|_| 0.01))
                    .columns(shown.iter().map(|_| 1usize))?,
            )?;
        }
        out.send_columns(
            paths::PED_BODIES,
            self.times(0..n),
            Points2D::update_fields()
                .with_positions(self.frames.iter().flat_map(|f| f.peds.iter().copied()))
                .with_colors(
                    self.frames
                        .iter()
                        .flat_map(|f| f.peds.iter().map(|_| Color::from_rgb(150, 160, 175))),
                )
                .with_radii(
                    self.frames
                        .iter()
                        .flat_map(|f| f.peds.iter().map(|_| self.radius)),
                )
                .columns(self.frames.iter().map(|f| f.peds.len()))?,
        )?;
        let events: Vec<(usize, String)> = ended
            .robots
            .iter()
            .map(|r| {
                (
                    r.steps as usize,
                    format!(
                        "robot_{} ended: {} after {} steps",
                        r.robot,
                        r.outcome.name(),
                        r.steps
                    ),
                )
            })
            .collect();
        out.send_columns(
            paths::EVENTS,
            self.times(events.iter().map(|e| e.0)),
            TextLog::update_fields()
                .with_many_text(events.iter().map(|e| e.1.clone()))
                .columns_of_unit_batches()?,
        )?;
        out.encode()
    }
}

fn active_peds(env: &MultiCrowdEnv) -> Vec<[f32; 2]> {
    let s = env.single().snapshot();
    (0..s.ped_pos.len())
        .filter(|&j| s.ped_active[j])
        .map(|j| s.ped_pos[j].to_array())
        .collect()
}
