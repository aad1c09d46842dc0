//! The social-navigation metrics on real episodes agree with the record's own counts
//! (docs/evaluation.md, "Social-navigation metrics").

use throng::eval::{Baseline, BaselineSpec, PolicySpec, SweepConfig, run_sweep};

#[test]
fn social_metrics_agree_with_the_episode_record() {
    let cfg = SweepConfig {
        densities: vec![21],
        seeds: vec![9],
        episodes: 20,
        ..SweepConfig::default()
    };
    let specs: Vec<Box<dyn PolicySpec>> = vec![
        Box::new(BaselineSpec::new(Baseline::Orca)),
        Box::new(BaselineSpec::new(Baseline::Sfm)),
    ];
    let cells = run_sweep(&specs, &cfg, &|| {}).unwrap();
    let mut contacts = 0;
    for e in cells.iter().flat_map(|c| &c.episodes) {
        let s = &e.social;
        // the same contact test as the env's (centre distance < 0.3): the split never exceeds it
        assert!(s.robot_on_ped_collisions + s.ped_on_robot_collisions <= e.collisions);
        contacts += e.collisions;
        // surface distance = centre distance − 0.3, to f32 rounding
        assert!(
            (s.min_surface_dist - e.min_clearance()).abs() < 1e-5,
            "{e:?}"
        );
        assert_eq!(e.collisions > 0, s.min_surface_dist < 0.0, "{e:?}");
        // SPL: 0 on failure, in (0, 1] on success, = path efficiency where p ≥ ℓ
        if e.success() {
            assert!(s.spl > 0.0 && s.spl <= 1.0);
            if e.path_length >= e.straight_line {
                assert!((s.spl - e.path_efficiency().unwrap()).abs() < 1e-12);
            }
            // reached within 0.2 of the goal
            let g = s.goal_traversal_ratio.unwrap();
            assert!(g > 1.0 - 0.2 / e.straight_line && g <= 1.0, "{g}");
        } else {
            assert_eq!(s.spl, 0.0);
        }
        assert!((s.path_length_ratio.unwrap() - e.path_length / e.straight_line).abs() < 1e-12);
        // mean speed over steps = path length / duration
        assert!(
            (s.speed.mean().unwrap() - e.avg_speed()).abs() < 1e-4,
            "{e:?}"
        );
        let shares = s.intimate_share + s.personal_share + s.social_share;
        assert!((0.0..=1.0 + 1e-12).contains(&shares));
        // time inside d_P = 0.5 (centres) is inside the intimate or personal band (surface < 0.6)
        assert!(
            e.time_in_personal_space() / (e.steps as f64 / 10.0)
                <= s.intimate_share + s.personal_share + 1e-12
        );
        if let Some(t) = s.min_ttc {
            assert!(t > 0.0);
        }
        assert!(s.heading_change >= 0.0);
    }
    assert!(contacts > 0, "the check needs contacts at N = 21");
}
