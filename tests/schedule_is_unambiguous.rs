//! The step schedule is built with `ambiguity_detection: Error`: any system pair with
//! conflicting access and no declared order would make the first step panic.

use throng::env::{CrowdEnv, EnvConfig};
use throng::sim::builtin_scenarios::Scenario;

#[test]
fn step_schedule_builds_without_ambiguities() {
    for sc in Scenario::ALL {
        let mut env = CrowdEnv::new(EnvConfig::training(sc), 1).unwrap();
        env.reset(None);
        let step = env.step(&[0.0, -1.0, 1.0, 0.0, 0.0]);
        assert_eq!(step.info.episode_steps, 1);
    }
}

#[test]
fn strict_settings_reject_an_ambiguous_pair() {
    use bevy_ecs::prelude::*;
    #[derive(Resource, Default)]
    struct Counter(u32);
    fn a(mut c: ResMut<Counter>) {
        c.0 += 1;
    }
    fn b(mut c: ResMut<Counter>) {
        c.0 *= 2;
    }
    let mut world = World::new();
    world.init_resource::<Counter>();
    let mut schedule = Schedule::default();
    schedule.set_build_settings(throng::sim::strict_build_settings());
    schedule.add_systems((a, b));
    assert!(schedule.initialize(&mut world).is_err());
}
