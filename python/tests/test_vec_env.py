"""throng.VecEnv behind SB3's VecEnv interface."""

import sys
import threading
import time

import numpy as np
import pytest

import throng


def test_shapes_dtypes_and_a_fresh_obs_array_per_step():
    venv = throng.VecEnv(8, num_npcs=11, seed=1, threads=2)
    obs = venv.reset()
    assert obs.shape == (8, 115) and obs.dtype == np.float32 and obs.flags.writeable
    assert len(venv.reset_infos) == 8 and venv.reset_infos[0]["active_npc_count"] == 11
    before = obs.copy()
    obs2, rewards, dones, infos = venv.step(np.zeros((8, 5), np.float32))
    # SB3's rollout buffer stores the previous obs *after* step(): it must not be overwritten.
    assert np.array_equal(obs, before) and obs2 is not obs
    assert rewards.shape == (8,) and rewards.dtype == np.float32
    assert dones.shape == (8,) and dones.dtype == np.bool_
    assert isinstance(infos, list) and len(infos) == 8 and all(type(i) is dict for i in infos)


def test_seed_applies_at_the_next_reset_with_the_authors_stride():
    venv = throng.VecEnv(4, num_npcs=11, seed=0)
    assert venv.seed(42) == [42, 1042, 2042, 3042]
    a = venv.reset()
    venv.step(np.zeros((4, 5), np.float32))
    venv.seed(42)
    assert np.array_equal(venv.reset(), a)
    single = throng.CrowdEnv(num_npcs=11, seed=1042)
    assert np.array_equal(single.reset()[0], a[1])


def test_truncation_auto_reset_and_terminal_observation():
    venv = throng.VecEnv(3, num_npcs=5, max_steps=4, seed=2)
    venv.reset()
    zeros = np.zeros((3, 5), np.float32)
    for _ in range(3):
        _, _, dones, infos = venv.step(zeros)
        assert not dones.any() and all("terminal_observation" not in i for i in infos)
    obs, _, dones, infos = venv.step(zeros)
    assert dones.all()
    for i, info in enumerate(infos):
        assert info["TimeLimit.truncated"] is True
        term = info["terminal_observation"]
        assert term.shape == (115,) and term.dtype == np.float32
        assert not np.array_equal(term, obs[i])  # obs already shows the new episode
        assert info["episode"]["l"] == 4 and info["episode_steps"] == 4
    _, _, _, infos = venv.step(zeros)
    assert infos[0]["episode_steps"] == 1


def test_training_preset_is_the_authors_split_and_density():
    venv = throng.VecEnv.training(64, seed=0)
    assert venv.get_attr("scenario") == ["random"] * 32 + ["circle"] * 32
    venv.reset()
    counts = venv.get_attr("active_npc_count")
    assert set(counts) <= set(range(11, 17)) and len(set(counts)) > 3
    assert venv.get_attr("num_npcs", indices=[0]) == [16]
    assert venv.get_attr("render_mode") == [None] * 64
    assert venv.env_is_wrapped(object) == [False] * 64


def test_beta3_runs_on_the_global_step_count_and_reset_zeroes_it():
    venv = throng.VecEnv(4, num_npcs=5, seed=3)
    venv.reset()
    venv.step(np.zeros((4, 5), np.float32))
    assert venv.total_steps == 4
    venv.total_steps = 12_000_000  # PSS_Social's anneal ends at 12 M steps: β3 = 1.0
    _, _, _, infos = venv.step(np.zeros((4, 5), np.float32))
    assert infos[0]["beta3"] == 1.0
    venv.reset()
    assert venv.total_steps == 0


def test_the_gil_is_released_while_rust_steps():
    """With forced GIL switches effectively off, another Python thread can only run while the
    stepping thread has released the GIL."""
    venv = throng.VecEnv(256, num_npcs=21, seed=4, threads=2)
    venv.reset()
    actions = np.zeros((256, 5), np.float32)
    ticks = 0
    done = threading.Event()

    def spin():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0)  # hands the GIL back at once, so the main thread is never starved

    old = sys.getswitchinterval()
    sys.setswitchinterval(30.0)
    worker = threading.Thread(target=spin)
    worker.start()
    try:
        advanced = 0
        for _ in range(20):
            before = ticks
            venv.step(actions)
            advanced += ticks > before
    finally:
        done.set()
        worker.join()
        sys.setswitchinterval(old)
    assert advanced > 0


def test_sb3_sees_a_vec_env():
    sb3 = pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.vec_env import VecEnv, VecNormalize

    venv = throng.VecEnv(4, num_npcs=11, seed=0)
    assert isinstance(venv, VecEnv)
    norm = VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=10.0)
    norm.reset()
    norm.step(np.zeros((4, 5), np.float32))
    model = sb3.PPO("MlpPolicy", norm, n_steps=64, batch_size=64, n_epochs=1, seed=0)
    model.learn(256)


def test_sb3_check_env_passes_on_crowd_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    check_env(throng.CrowdEnv(num_npcs=11), warn=True)
