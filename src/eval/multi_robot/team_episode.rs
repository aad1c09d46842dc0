//! One episode of K robots: each robot's actions from its own policy instance, and how each
//! robot's part ended.

use crate::env::{MultiCrowdEnv, MultiStep, Outcome};
use crate::eval::policy::{Policy, PolicySpec};

/// How one robot's part of an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RobotEpisode {
    /// Robot index, 0..K.
    pub robot: usize,
    /// Its outcome: [`Outcome::SafeSuccess`] only without any pedestrian or robot contact.
    pub outcome: Outcome,
    /// Steps it took part in.
    pub steps: u32,
    /// Σ pedestrian contact steps.
    pub ped_collisions: usize,
    /// Σ robot contact steps.
    pub robot_collisions: usize,
}

/// One episode of K robots.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamEpisode {
    /// Episode index in its cell.
    pub episode: usize,
    /// Each robot's part, by robot.
    pub robots: Vec<RobotEpisode>,
}

impl TeamEpisode {
    /// Team success: every robot reached its goal without any contact.
    pub fn team_success(&self) -> bool {
        self.robots
            .iter()
            .all(|r| r.outcome == Outcome::SafeSuccess)
    }

    /// The first robot (by index) that did not reach its goal safely, for failure indexes.
    pub fn first_failure(&self) -> Option<&RobotEpisode> {
        self.robots
            .iter()
            .find(|r| r.outcome != Outcome::SafeSuccess)
    }
}

/// Runs `episodes` consecutive episodes of `env` (its layout stream continuing), every robot
/// driven by its own instance of `spec`'s policy (built for the env's layout seed), each
/// acting on what its robot observes ([`Policy::act_in_view`]).
pub fn run_team_episodes(
    spec: &dyn PolicySpec,
    env: &mut MultiCrowdEnv,
    seed: u64,
    episodes: usize,
    progress: &(dyn Fn() + Sync),
) -> Vec<TeamEpisode> {
    run_team_episodes_watched(spec, env, seed, episodes, progress, &mut |_, _, _| {})
}

/// What [`run_team_episodes_watched`] shows its watcher: the episode, the env, and the step
/// just taken (`None` right after the reset).
pub type TeamWatcher<'a> = dyn FnMut(usize, &MultiCrowdEnv, Option<&MultiStep>) + 'a;

/// [`run_team_episodes`], calling `watch` after each reset and each step (for recordings).
pub fn run_team_episodes_watched(
    spec: &dyn PolicySpec,
    env: &mut MultiCrowdEnv,
    seed: u64,
    episodes: usize,
    progress: &(dyn Fn() + Sync),
    watch: &mut TeamWatcher<'_>,
) -> Vec<TeamEpisode> {
    let k = env.robots();
    let mut policies: Vec<Box<dyn Policy>> = (0..k).map(|_| spec.build_for_seed(seed)).collect();
    let mut out = Vec::with_capacity(episodes);
    for episode in 0..episodes {
        let mut obs = env.reset(None);
        policies.iter_mut().for_each(|p| p.reset());
        watch(episode, env, None);
        let mut ends: Vec<Option<RobotEpisode>> = vec![None; k];
        let mut robot_collisions = vec![0usize; k];
        loop {
            let actions: Vec<(usize, [f32; 5])> = (0..k)
                .filter(|&r| env.live()[r])
                .map(|r| {
                    let view = env.view(r);
                    (r, policies[r].act_in_view(env.single(), &view, &obs[r]))
                })
                .collect();
            let step = env
                .step(&actions)
                .expect("invariant: one action for each live robot");
            watch(episode, env, Some(&step));
            for r in &step.robots {
                obs[r.robot] = r.step.obs;
                robot_collisions[r.robot] = r.episode_robot_collisions;
                if r.done() {
                    let single = Outcome::of(&r.step.info);
                    let outcome = match single {
                        Outcome::SafeSuccess if r.episode_robot_collisions > 0 => {
                            Outcome::SuccessWithCollision
                        }
                        other => other,
                    };
                    ends[r.robot] = Some(RobotEpisode {
                        robot: r.robot,
                        outcome,
                        steps: r.step.info.episode_steps,
                        ped_collisions: r.step.info.episode_collisions,
                        robot_collisions: r.episode_robot_collisions,
                    });
                }
            }
            if step.all_done {
                break;
            }
        }
        out.push(TeamEpisode {
            episode,
            robots: ends
                .into_iter()
                .map(|e| e.expect("invariant: every robot finished"))
                .collect(),
        });
        progress();
    }
    out
}
