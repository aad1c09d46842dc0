"""A fitted pedestrian parameter set (``crowd="assets/crowds/ucy_sfm.toml"``, docs/realism.md)
through throng.CrowdEnv and throng.VecEnv: it steers a built-in scenario's crowd otherwise than
the paper's constants, equal seeds give equal trajectories, the env passes Gymnasium's checker,
and a missing set, a set for a scenario file or one of another model than ``pedestrians`` is one
ValueError line."""

import numpy as np
import pytest

import throng

from conftest import REPO
from test_gym import assert_check_env_passes

FITTED = REPO / "assets" / "crowds" / "ucy_sfm.toml"
DOORWAY = REPO / "assets" / "scenarios" / "doorway.toml"


def crowd_path(**kw):
    env = throng.CrowdEnv(num_npcs=12, seed=5, **kw)
    env.reset()
    out = []
    for _ in range(40):
        env.step(np.zeros(5, np.float32))
        out.append(env.positions().copy())
    return np.array(out)


def test_the_fitted_set_moves_the_crowd_otherwise_and_deterministically():
    fitted = crowd_path(crowd=FITTED)
    assert np.array_equal(fitted, crowd_path(crowd=str(FITTED)))
    assert not np.array_equal(fitted, crowd_path())


def test_a_crowd_set_env_passes_check_env_and_trains_as_a_vec_env():
    assert_check_env_passes(throng.CrowdEnv(num_npcs=11, seed=0, crowd=FITTED))
    v = throng.VecEnv.training(n_envs=2, seed=1, crowd=FITTED)
    obs = v.reset()
    assert obs.shape == (2, throng.OBS_DIM)
    v.step(np.zeros((2, 5), np.float32))


@pytest.mark.parametrize("kw, match", [
    (dict(crowd="no/such/crowd.toml"), "crowd: "),
    (dict(crowd=FITTED, scenario=DOORWAY), "crowd cannot be combined with scenario file"),
    (dict(crowd=FITTED, pedestrians="orca"), "for sfm pedestrians but the env's pedestrians are orca"),
])
def test_bad_crowd_options_are_one_value_error_line(kw, match):
    with pytest.raises(ValueError, match=match) as e:
        throng.CrowdEnv(num_npcs=11, seed=0, **kw)
    assert "\n" not in str(e.value)
