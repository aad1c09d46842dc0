"""Same seed and actions → same observations, rewards and flags through Python as through the
Rust CrowdEnv (examples/py_parity.rs, which builds its config with the Rust API alone), built-in
scenarios and scenario files (with and without a lidar), and the Python VecEnv equals
independent CrowdEnvs stepped with SB3's auto-reset."""

import numpy as np
import pytest

import throng

from conftest import REPO

CONFIGS = [
    dict(num_npcs=21, scenario="random", rng="reference", k_cap=16, sort=True,
         reward="pss_social", max_steps=100, density=None, pedestrians="sfm", seed=42),
    dict(num_npcs=16, scenario="circle", rng="fast", k_cap=16, sort=True,
         reward="pss_only", max_steps=60, density=[11, 16], pedestrians="sfm", seed=7),
    dict(num_npcs=24, scenario="corridor", rng="fast", k_cap=24, sort=False,
         reward="baseline", max_steps=40, density=None, pedestrians="orca", seed=3),
]


def actions(n, seed):
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, 5)).astype(np.float32)


def assert_same_trajectory(env, rust, acts, file_info=False):
    """Steps `env` (resetting on done) through `acts` and compares every step with `rust`."""
    obs, info = env.reset()
    resets = iter(rust["resets"])
    first = next(resets)
    assert np.array_equal(obs, np.float32(first["obs"]))
    assert info["active_npc_count"] == first["active"]
    n_done = 0
    for t, (a, want) in enumerate(zip(acts, rust["steps"], strict=True)):
        obs, reward, terminated, truncated, info = env.step(a)
        assert np.array_equal(obs, np.float32(want["obs"])), t
        assert reward == want["reward"], t
        assert info["r_ext"] == want["r_env"] and info["r_pss"] == want["r_pss"], t
        assert (terminated, truncated) == (want["terminated"], want["truncated"]), t
        for key, rkey in [("collisions", "collisions"), ("goal_reached", "goal_reached"),
                          ("freezing", "freezing")]:
            assert info[key] == want[rkey], (t, key)
        assert np.float32(info["min_dist_to_npc"]) == np.float32(want["min_dist"]), t
        assert np.float32(info["dist_to_goal"]) == np.float32(want["dist_to_goal"]), t
        if file_info:
            assert info["obstacle_collisions"] == want["obstacle_collisions"], t
            assert (np.float32(info["min_obstacle_clearance"])
                    == np.float32(want["min_obstacle_clearance"])), t
        if terminated or truncated:
            n_done += 1
            obs, info = env.reset()
            r = next(resets)
            assert np.array_equal(obs, np.float32(r["obs"])), t
            assert info["active_npc_count"] == r["active"], t
    assert n_done >= 2, "the comparison should span several episodes"


@pytest.mark.parametrize("cfg", CONFIGS, ids=lambda c: f"{c['scenario']}-{c['rng']}")
def test_python_crowd_env_equals_rust_crowd_env(cfg, rust_trace):
    acts = actions(250, cfg["seed"])
    toml = REPO / "assets" / "configs" / f"{cfg['reward']}.toml"
    rust = rust_trace(dict(cfg, reward_toml=str(toml)), acts)
    kw = dict(cfg, density=tuple(cfg["density"]) if cfg["density"] else None)
    assert_same_trajectory(throng.CrowdEnv(**kw), rust, acts)


DOORWAY = REPO / "assets" / "scenarios" / "doorway.toml"


@pytest.mark.parametrize("lidar", [False, True], ids=["doorway", "doorway+lidar"])
def test_python_equals_rust_on_a_scenario_file(lidar, rust_trace, tmp_path):
    # doorway.toml's episodes last 150 steps: 320 actions span at least two of them.
    path = DOORWAY
    cfg = dict(rng="reference", k_cap=16, sort=True, reward="pss_social", seed=42)
    if lidar:
        path = tmp_path / "doorway_lidar.toml"
        lidar_table = "\n[observation]\nlidar = { rays = 32, range = 3.0 }\n"
        path.write_text(DOORWAY.read_text() + lidar_table)
        cfg = dict(rng="fast", k_cap=8, sort=False, reward="baseline", seed=7)
    acts = actions(320, cfg["seed"])
    toml = REPO / "assets" / "configs" / f"{cfg['reward']}.toml"
    rust = rust_trace(dict(cfg, scenario_file=str(path), reward_toml=str(toml)), acts)
    assert len(rust["resets"][0]["obs"]) == (147 if lidar else 115)
    env = throng.CrowdEnv(scenario=str(path), **cfg)
    assert_same_trajectory(env, rust, acts, file_info=True)


@pytest.mark.parametrize("scenario", ["random", "random:0.5,circle:0.5"])
def test_vec_env_equals_crowd_envs_with_sb3_auto_reset(scenario):
    n, seed = 6, 11
    venv = throng.VecEnv(n, num_npcs=16, density=(11, 16), scenario=scenario, rng="fast",
                         max_steps=30, seed=seed, threads=2)
    names = venv.get_attr("scenario")
    envs = [throng.CrowdEnv(num_npcs=16, density=(11, 16), scenario=names[i], rng="fast",
                            max_steps=30, seed=seed + 1000 * i) for i in range(n)]
    obs = venv.reset()
    assert np.array_equal(obs, np.stack([e.reset()[0] for e in envs]))
    dones_seen = 0
    for t, a in enumerate(actions(33 * n, 5).reshape(33, n, 5)):
        obs, rewards, dones, infos = venv.step(a)
        for i, e in enumerate(envs):
            o, r, term, trunc, info = e.step(a[i])
            assert rewards[i] == np.float32(r), (t, i)  # β3 is constant (2.0) this early
            assert dones[i] == (term or trunc), (t, i)
            assert infos[i]["TimeLimit.truncated"] == trunc
            if dones[i]:
                dones_seen += 1
                assert np.array_equal(infos[i]["terminal_observation"], o), (t, i)
                o, _ = e.reset()
            else:
                assert "terminal_observation" not in infos[i]
            assert np.array_equal(obs[i], o), (t, i)
    assert dones_seen >= n  # every env hit its 30-step limit at least once
