"""The authors' episodes through the Python API: the golden traces (measured from the authors'
environment, `tests/data/reference-traces.json`) replayed with `throng.CrowdEnv`, with the Rust
test's tolerances (tests/golden_trace_parity.rs)."""

import numpy as np

import throng

STATE_TOL = 1e-6
OBS_TOL = 1e-6
REWARD_TOL = 1e-6


def f32(x):
    return np.asarray(x, dtype=np.float32)


def test_reference_rng_seed_42_gives_the_authors_layouts_and_replays_their_episodes(golden):
    env = throng.CrowdEnv(num_npcs=11, scenario="random", rng="reference", seed=42)
    episodes = golden["eval_trace"]["episodes"]
    assert len(episodes) >= 2
    for e, ep in enumerate(episodes):
        # Consecutive resets continue numpy's global stream, as the authors' evaluation does.
        obs, info = env.reset(seed=42) if e == 0 else env.reset()
        assert info["active_npc_count"] == 11
        assert np.array_equal(env.positions(), f32(ep["init"]["pos"])), f"episode {e} starts"
        assert np.array_equal(env.goals(), f32(ep["init"]["goal"])), f"episode {e} goals"
        np.testing.assert_allclose(obs, f32(ep["init_obs"]), rtol=0, atol=OBS_TOL)
        for t, s in enumerate(ep["steps"]):
            where = f"episode {e} step {t}"
            obs, _, terminated, truncated, info = env.step(f32(s["action"]))
            assert (terminated or truncated) == s["done"], where
            assert truncated == s["truncated"], where
            assert info["collisions"] == s["collisions"], where
            assert info["goal_reached"] == s["goal_reached"], where
            assert info["freezing"] == s["freezing"], where
            assert abs(info["min_dist_to_npc"] - s["min_dist"]) <= STATE_TOL, where
            assert abs(info["dist_to_goal"] - s["dist_to_goal"]) <= STATE_TOL, where
            assert abs(info["r_ext"] - s["reward_env"]) <= REWARD_TOL, where
            assert abs(info["r_pss"] - s["r_pss"]) <= REWARD_TOL, where
            want = s["terminal_obs"] if s["done"] else s["obs"]
            np.testing.assert_allclose(obs, f32(want), rtol=0, atol=OBS_TOL, err_msg=where)
            if not s["done"]:
                np.testing.assert_allclose(env.positions(), f32(s["state_after"]["pos"]),
                                           rtol=0, atol=STATE_TOL, err_msg=where)


def test_training_trace_with_density_and_parked_slots(golden):
    tr = golden["train_env_trace"]
    # The trace seeds numpy's global stream with 10 before construction (see its "desc").
    env = throng.CrowdEnv(num_npcs=16, scenario="circle", density=(11, 16), seed=10)
    obs, info = env.reset()
    assert info["active_npc_count"] == tr["active_npc_count"]
    np.testing.assert_allclose(env.positions(), f32(tr["init"]["pos"]), rtol=0, atol=STATE_TOL)
    np.testing.assert_allclose(obs, f32(tr["init_obs"]), rtol=0, atol=OBS_TOL)
    for t, s in enumerate(tr["steps"]):
        obs, _, _, _, info = env.step(f32(s["action"]))
        assert info["collisions"] == s["collisions"], t
        assert abs(info["r_ext"] - s["reward_env"]) <= REWARD_TOL, t
        np.testing.assert_allclose(obs, f32(s["obs"]), rtol=0, atol=OBS_TOL, err_msg=str(t))
        np.testing.assert_allclose(env.positions(), f32(s["state_after"]["pos"]),
                                   rtol=0, atol=STATE_TOL, err_msg=str(t))
