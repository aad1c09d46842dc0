"""throng.ParallelEnv: PettingZoo's Parallel API and seed tests, K = 1 as CrowdEnv, each robot
finishing on its own, bad action dicts as ValueErrors naming the agent."""

import importlib.util
import runpy
from pathlib import Path

import numpy as np
import pytest

import throng

pettingzoo_test = pytest.importorskip("pettingzoo.test")
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "parallel_sb3.py"
REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("robots", [1, 2, 4])
def test_pettingzoo_parallel_api_test_passes(robots):
    env = throng.ParallelEnv(robots=robots, num_npcs=5, seed=1)
    pettingzoo_test.parallel_api_test(env, num_cycles=300)


def test_pettingzoo_parallel_api_test_passes_on_a_scenario_file():
    # doorway.toml has no [[robots]]: every robot takes [robot]'s rules (west to east)
    env = throng.ParallelEnv(robots=3, scenario=str(REPO / "assets/scenarios/doorway.toml"), seed=2)
    pettingzoo_test.parallel_api_test(env, num_cycles=200)
    obs, infos = env.reset(seed=3)
    for a, (x, y, gx, gy) in env.bodies().items():
        assert -1.8 <= x <= -0.6 and 0.6 <= gx <= 1.8, (a, x, gx)


def test_pettingzoo_parallel_seed_test_passes():
    pettingzoo_test.parallel_seed_test(
        lambda: throng.ParallelEnv(robots=3, num_npcs=7, scenario="circle", seed=4)
    )


def test_one_robot_is_crowd_env():
    single = throng.CrowdEnv(num_npcs=11, seed=2)
    multi = throng.ParallelEnv(robots=1, num_npcs=11, seed=2)
    obs, _ = single.reset(seed=5)
    mobs, _ = multi.reset(seed=5)
    np.testing.assert_array_equal(mobs["robot_0"], obs)
    rng = np.random.default_rng(0)
    for _ in range(100):
        a = rng.uniform(-1, 1, 5).astype(np.float32)
        o, r, te, tr, info = single.step(a)
        mo, mr, mte, mtr, minfo = multi.step({"robot_0": a})
        np.testing.assert_array_equal(mo["robot_0"], o)
        assert (mr["robot_0"], mte["robot_0"], mtr["robot_0"]) == (r, te, tr)
        assert minfo["robot_0"]["collisions"] == info["collisions"]
        assert minfo["robot_0"]["robot_collisions"] == 0
        if te or tr:
            assert multi.agents == []
            break


def test_robots_finish_on_their_own_and_leave_agents():
    env = throng.ParallelEnv(robots=3, num_npcs=3, seed=0)
    env.reset(seed=0)
    seen_done = set()
    while env.agents:
        bodies = env.bodies()
        actions = {}
        for a in env.agents:
            x, y, gx, gy = bodies[a]
            d = np.array([gx - x, gy - y])
            u = d / max(np.linalg.norm(d), 1e-6) * min(np.linalg.norm(d), 1.0)
            # robot_0 drives to its goal, the others stand (no force)
            if a != "robot_0":
                u = np.zeros(2)
            actions[a] = np.array([-1, -1 + 2 * max(0, -u[0]), -1 + 2 * max(0, u[0]),
                                   -1 + 2 * max(0, -u[1]), -1 + 2 * max(0, u[1])],
                                  dtype=np.float32) if a == "robot_0" else np.zeros(5, np.float32)
        obs, rew, term, trunc, info = env.step(actions)
        assert set(obs) == set(actions)
        assert not seen_done & set(obs), "a finished robot came back"
        seen_done |= {a for a in obs if term[a] or trunc[a]}
        for a in obs:
            assert obs[a].shape == (115,) and np.isfinite(obs[a]).all()
            assert info[a]["robot_collisions"] >= 0
    assert seen_done == {"robot_0", "robot_1", "robot_2"}
    x, y, _, _ = env.bodies()["robot_0"]
    assert x <= -100 and y <= -100, "a finished robot is parked"


def test_bad_robot_counts_are_value_errors():
    for k in (0, 9):
        with pytest.raises(ValueError, match=rf"^{k} robots requested; use 1 ≤ --robots ≤ 8$"):
            throng.ParallelEnv(robots=k)
    with pytest.raises(ValueError, match="not a recorded crowd's replay"):
        throng.ParallelEnv(robots=2, scenario="assets/scenarios/real_crowds/zara01.toml")


def test_bad_action_dicts_name_the_agent():
    env = throng.ParallelEnv(robots=2, num_npcs=5, seed=0)
    env.reset(seed=1)
    ok = np.zeros(5, np.float32)
    with pytest.raises(ValueError, match="no action for agent 'robot_1'"):
        env.step({"robot_0": ok})
    with pytest.raises(ValueError, match="unknown agent 'robot_2'"):
        env.step({"robot_0": ok, "robot_1": ok, "robot_2": ok})
    with pytest.raises(ValueError, match="unknown agent 'pedestrian'"):
        env.step({"robot_0": ok, "pedestrian": ok})
    with pytest.raises(ValueError, match=r"agent 'robot_1': action shape \(4,\) is not \(5,\)"):
        env.step({"robot_0": ok, "robot_1": np.zeros(4)})
    with pytest.raises(ValueError, match="agent 'robot_0': action .* non-finite"):
        env.step({"robot_0": np.full(5, np.nan), "robot_1": ok})
    with pytest.raises(ValueError, match="agent 'robot_1'"):
        env.step({"robot_0": ok, "robot_1": "fast"})
    # nothing moved: the env still steps
    obs, *_ = env.step({"robot_0": ok, "robot_1": ok})
    assert set(obs) == {"robot_0", "robot_1"}


@pytest.mark.skipif(
    importlib.util.find_spec("supersuit") is None,
    reason="supersuit is not installed (pip install supersuit)",
)
def test_supersuit_vector_env_runs_team_episodes():
    vec_env = runpy.run_path(str(EXAMPLE))["vec_env"]
    venv = vec_env(robots=3, seed=0)
    obs, _ = venv.reset(seed=0)
    team_ends = 0
    for _ in range(400):
        obs, rewards, terminated, truncated, _ = venv.step(np.zeros((3, 5), np.float32))
        assert obs.shape == (3, 115) and rewards.shape == (3,)
        team_ends += int((terminated | truncated).all())
    # at most 100 steps an episode: at least 4 team episodes ended and were reset
    assert team_ends >= 4


@pytest.mark.skipif(
    importlib.util.find_spec("stable_baselines3") is None
    or importlib.util.find_spec("supersuit") is None,
    reason="stable-baselines3 and supersuit are not installed (pip install throng[sb3] supersuit)",
)
def test_sb3_trains_through_supersuit():
    train = runpy.run_path(str(EXAMPLE))["train"]
    model = train(robots=2, steps=256)
    assert model.num_timesteps >= 256
