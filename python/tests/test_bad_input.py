"""Bad input gives one clear Python exception, never a crash, and the env stays usable."""

import gymnasium as gym
import numpy as np
import pytest

import throng

GOOD = np.zeros(5, np.float32)


@pytest.fixture
def env():
    e = throng.CrowdEnv(num_npcs=11, seed=0)
    e.reset()
    return e


@pytest.mark.parametrize(
    "action, exc, match",
    [
        (np.zeros(4, np.float32), ValueError, r"action shape \(4,\) is not \(5,\)"),
        (np.zeros((1, 5), np.float32), ValueError, r"action shape \(1, 5\) is not \(5,\)"),
        (np.zeros(5, np.complex64), TypeError, "dtype complex64 is not a real number type"),
        (np.array(["a"] * 5), TypeError, "is not a real number type"),
        (np.zeros(5, bool), TypeError, "dtype bool is not a real number type"),
        ([0.0, 0.1, [1.0], 0.0, 0.0], ValueError, "action must be an array of numbers"),
        (None, TypeError, "dtype object is not a real number type"),
        (np.array([0, 0, np.nan, 0, 0], np.float32), ValueError,
         r"non-finite value \(NaN\) at index 2"),
        (np.array([0, 0, 0, np.inf, 0]), ValueError, r"non-finite value \(inf\) at index 3"),
        (np.array([1e39, 0, 0, 0, 0]), ValueError, "non-finite value"),  # overflows float32
    ],
)
def test_bad_actions_raise_and_the_env_keeps_working(env, action, exc, match):
    check_bad_action(env, action, exc, match)


@pytest.mark.parametrize("kinematics", ["unicycle", "diff_drive"])
@pytest.mark.parametrize(
    "action, exc, match",
    [
        (np.zeros(2, np.float32), ValueError, r"action shape \(2,\) is not \(5,\)"),
        (np.array([0, np.nan, 0, 0, 0], np.float32), ValueError,
         r"non-finite value \(NaN\) at index 1"),
    ],
)
def test_bad_actions_on_a_base_raise_and_the_env_keeps_working(kinematics, action, exc, match):
    e = throng.CrowdEnv(num_npcs=11, seed=0, kinematics=kinematics)
    e.reset()
    check_bad_action(e, action, exc, match)


def check_bad_action(env, action, exc, match):
    with pytest.raises(exc, match=match):
        env.step(action)
    env.step(GOOD)
    env.step([0.0, 0.5, -0.5, 1, 0])  # a list of numbers and other real dtypes are fine
    env.step(np.zeros(5, np.float64))


def test_bad_vec_actions_name_the_env():
    venv = throng.VecEnv(4, num_npcs=5, seed=0)
    venv.reset()
    a = np.zeros((4, 5), np.float32)
    a[3, 1] = np.nan
    nan_in_env_3 = r"action of env 3 has a non-finite value \(NaN\) at index 1"
    with pytest.raises(ValueError, match=nan_in_env_3):
        venv.step(a)
    with pytest.raises(ValueError, match=r"action shape \(3, 5\) is not \(4, 5\)"):
        venv.step(np.zeros((3, 5), np.float32))
    with pytest.raises(ValueError, match=r"action shape \(20,\) is not \(4, 5\)"):
        venv.step(np.zeros(20, np.float32))
    with pytest.raises(RuntimeError, match="step_async"):
        venv.step_wait()
    venv.step(np.zeros((4, 5), np.float32))


def test_the_native_layer_refuses_what_the_python_layer_would_convert():
    # Called directly, the Rust side still checks dtype and shape instead of reading garbage.
    args = dict(num_npcs=11, scenario="random", rng="reference", k_cap=16, sort=True,
                reward="pss_social", max_steps=100, density=None, pedestrians="sfm",
                kinematics=None, crowd=None)
    native = throng._native.CrowdEnv(args, 0)
    native.reset()
    with pytest.raises(TypeError, match="float32 array of shape"):
        native.step(np.zeros(5, np.float64))
    with pytest.raises(ValueError, match=r"action shape \(6,\) is not \(5,\)"):
        native.step(np.zeros(6, np.float32))
    native.step(np.zeros(5, np.float32))


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(num_npcs=25), ValueError,
         "25 pedestrians exceed the observation's 24 slots; use at most 24"),
        (dict(num_npcs=-1), ValueError, "num_npcs must be at least 0"),
        (dict(num_npcs=2.5), TypeError, "num_npcs must be an integer"),
        (dict(scenario="crowd"), ValueError, "unknown scenario 'crowd'; use one of random"),
        (dict(scenario="random:0.5,circle:0.5"), ValueError, "needs a VecEnv"),
        (dict(scenario=3), TypeError, "scenario must be a string"),
        (dict(rng="mt"), ValueError, "unknown RNG mode 'mt'"),
        (dict(reward="fancy"), ValueError, "unknown reward 'fancy'"),
        (dict(reward="/nonexistent/run.toml"), ValueError, "cannot read config"),
        (dict(pedestrians="boids"), ValueError, "unknown pedestrian model 'boids'"),
        (dict(k_cap=25), ValueError, "k_cap = 25 exceeds the 24 observation slots"),
        (dict(max_steps=0), ValueError, "max_steps must be at least 1"),
        (dict(num_npcs=16, density=(11, 17)), ValueError,
         "density range 11..=17 does not fit 16 slots"),
        (dict(density=(3,)), TypeError, r"density must be None or a \(min, max\) pair"),
        (dict(num_npcs=0, scenario="circle"), ValueError, "needs at least one pedestrian"),
        (dict(seed=2**32), ValueError, "exceeds the reference RNG's seed range"),
        (dict(seed=-3), ValueError, "seed must be at least 0"),
        (dict(render_mode="human"), ValueError, "no render mode"),
        (dict(kinematics="tank"), ValueError, "unknown kinematics 'tank'; use one of holonomic"),
        (dict(kinematics=3), TypeError, "kinematics must be a string"),
    ],
)
def test_bad_crowd_env_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        throng.CrowdEnv(**kwargs)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(n_envs=0), ValueError, "n_envs must be at least 1"),
        (dict(threads=0), ValueError, "threads must be at least 1"),
        (dict(num_npcs=30), ValueError, "30 pedestrians exceed"),
        (dict(scenario="random:0.5,crowd:0.5"), ValueError, "bad scenario mix"),
        (dict(n_envs=2, scenario="random:0.9,circle:0.9,corridor:0.1"), ValueError,
         "needs more than 2 envs"),
        (dict(n_envs=8, seed=2**32 - 5000), ValueError, r"seed \+ 1000·\(n_envs − 1\)"),
    ],
)
def test_bad_vec_env_options(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        throng.VecEnv(**kwargs)


def test_step_before_reset_is_refused():
    with pytest.raises(gym.error.ResetNeeded, match=r"call reset\(\) before step\(\)"):
        throng.CrowdEnv(num_npcs=3).step(GOOD)
    venv = throng.VecEnv(2, num_npcs=3)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step_async"):
        venv.step(np.zeros((2, 5), np.float32))


def test_reset_seed_checks():
    env = throng.CrowdEnv(num_npcs=3)
    with pytest.raises(ValueError, match="seed range"):
        env.reset(seed=2**40)
    env = throng.CrowdEnv(num_npcs=3, rng="fast")
    env.reset(seed=2**40)  # the fast stream takes 64-bit seeds
    venv = throng.VecEnv(2, num_npcs=3)
    with pytest.raises(TypeError, match="seed must be an integer"):
        venv.seed("x")
    with pytest.raises(AttributeError, match="no attribute 'speed'; available"):
        venv.get_attr("speed")
    with pytest.raises(AttributeError, match="configured at construction"):
        venv.set_attr("num_npcs", 3)
