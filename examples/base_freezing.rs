//! What the freezing metric counts on a robot base: of a controller's frozen steps (speed below
//! 0.05 with the goal not reached, docs/reference-mode.md §5), how many turn in place
//! (|ω| ≥ 0.5 rad/s) and how many stand still, on the paper's sweep (random scenario,
//! N = 11…21, 100 episodes per layout seed, the episodes `throng eval` runs).
//!
//! ```text
//! cargo run --release --example base_freezing -- unicycle \
//!     ORCA=orca@9,10,42,123,456 PSS_Social_unicycle=assets/policies/pss_social_unicycle/seed_9@9
//! ```
//!
//! Each argument after the base is `NAME=POLICY@SEEDS` (POLICY as `throng eval --policy`); one
//! CSV row per argument on stdout, summed over its seeds and densities.

use anyhow::{Context, anyhow};
use throng::agents::resolve_policy;
use throng::env::CrowdEnv;
use throng::eval::SweepConfig;
use throng::rl::DeviceKind;
use throng::sim::kinematics::KinematicsKind;

/// Turn rate above which a frozen step counts as turning in place, rad/s.
const TURNING: f32 = 0.5;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: base_freezing KINEMATICS NAME=POLICY@SEEDS...";
    let kind = KinematicsKind::from_name(&args.next().ok_or_else(|| anyhow!(usage))?)
        .map_err(anyhow::Error::msg)?;
    println!("agent,kinematics,episodes,steps,frozen_steps,frozen_turning,frozen_standing");
    for arg in args {
        let (name, rest) = arg.split_once('=').ok_or_else(|| anyhow!(usage))?;
        let (policy, seeds) = rest.split_once('@').ok_or_else(|| anyhow!(usage))?;
        let seeds: Vec<u64> = seeds
            .split(',')
            .map(|s| s.parse().with_context(|| format!("seed '{s}'")))
            .collect::<anyhow::Result<_>>()?;
        let spec = resolve_policy(policy, Some(name), DeviceKind::Flex)?;
        let cfg = SweepConfig {
            seeds,
            kinematics: Some(kind.with_defaults()),
            ..SweepConfig::default()
        };
        cfg.check_policy(spec.as_ref())?;
        let (mut episodes, mut steps, mut frozen, mut turning) = (0u64, 0u64, 0u64, 0u64);
        for &seed in &cfg.seeds {
            for &n in &cfg.densities {
                let mut env = CrowdEnv::new(cfg.env_config(n), seed)?;
                let mut policy = spec.build();
                for _ in 0..cfg.episodes {
                    let mut obs = env.reset(None);
                    policy.reset();
                    loop {
                        let action = policy.act(&env, &obs);
                        let step = env.step(&action);
                        steps += 1;
                        if step.info.freezing {
                            frozen += 1;
                            let w = env.robot_base().map_or(0.0, |b| b.w);
                            turning += u64::from(w.abs() >= TURNING);
                        }
                        let done = step.done();
                        obs = step.obs;
                        if done {
                            break;
                        }
                    }
                    episodes += 1;
                }
            }
        }
        println!(
            "{name},{},{episodes},{steps},{frozen},{turning},{}",
            kind.name(),
            frozen - turning
        );
    }
    Ok(())
}
