//! Same seed and config → identical results, whatever the thread count.

use throng::env::{EnvConfig, VecEnv, scenario_mix};
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::rng::RngMode;

fn run(threads: usize, rng: RngMode) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let configs: Vec<EnvConfig> = scenario_mix("random:0.5,circle:0.5", 8)
            .unwrap()
            .into_iter()
            .map(|sc| EnvConfig {
                rng,
                ..EnvConfig::training(sc)
            })
            .collect();
        let mut venv = VecEnv::new(configs, 3).unwrap();
        venv.reset();
        let mut digest = Vec::new();
        for t in 0..150u32 {
            let actions: Vec<[f32; 5]> = (0..venv.len())
                .map(|i| {
                    std::array::from_fn(|k| {
                        (((t as usize * 7 + i * 3 + k) % 11) as f32 / 5.0) - 1.0
                    })
                })
                .collect();
            let step = venv.step(&actions);
            for (o, r) in step.obs.iter().zip(&step.rewards) {
                digest.push(r.to_bits());
                digest.extend(o.iter().map(|x| x.to_bits() as u64));
            }
        }
        digest
    })
}

#[test]
fn vec_env_is_independent_of_thread_count() {
    for rng in [RngMode::Reference, RngMode::Fast] {
        let one = run(1, rng);
        assert_eq!(one, run(2, rng), "{rng:?}: 1 vs 2 threads");
        assert_eq!(one, run(4, rng), "{rng:?}: 1 vs 4 threads");
    }
}

#[test]
fn fast_and_reference_streams_differ_but_each_repeats() {
    let a = run(2, RngMode::Fast);
    assert_eq!(a, run(2, RngMode::Fast));
    assert_ne!(a, run(2, RngMode::Reference));
}

#[test]
fn eval_env_layouts_repeat_for_a_seed() {
    use throng::env::CrowdEnv;
    let mut a = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 21), 123).unwrap();
    let mut b = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 21), 999).unwrap();
    let first = a.reset(None);
    assert_eq!(first, b.reset(Some(123)));
    assert_ne!(first, a.reset(None));
}

#[test]
fn eval_sweep_is_independent_of_thread_count() {
    use throng::eval::{Baseline, BaselineSpec, PolicySpec, SweepConfig, run_sweep};
    let cfg = SweepConfig {
        densities: vec![13, 21],
        seeds: vec![9, 42],
        episodes: 10,
        ..SweepConfig::default()
    };
    let sweep = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let specs: Vec<Box<dyn PolicySpec>> = vec![
                Box::new(BaselineSpec::new(Baseline::Orca)),
                Box::new(BaselineSpec::new(Baseline::Sfm)),
            ];
            run_sweep(&specs, &cfg, &|| {})
                .unwrap()
                .into_iter()
                .map(|c| (c.agent, c.density, c.seed, c.episodes))
                .collect::<Vec<_>>()
        })
    };
    assert_eq!(sweep(1), sweep(3));
}
