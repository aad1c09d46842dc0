"""throng from Python: the PSS-Social crowd-navigation env as a Gymnasium env and an SB3 VecEnv.

``CrowdEnv`` is a ``gymnasium.Env`` (registered as ``throng/Crowd-v0``); ``VecEnv`` steps ``n``
envs in parallel in Rust (the GIL is released meanwhile) behind Stable-Baselines3's ``VecEnv``
interface. Both take the same options:

num_npcs     pedestrian slots, 0..24 (evaluation: all active); default 21
scenario     random | circle | corridor | intersection, or a scenario file (a .toml path such
             as "assets/scenarios/doorway.toml", as ``throng eval --scenario``); VecEnv also
             takes a mix such as "random:0.5,circle:0.5" or
             "file:assets/scenarios/doorway.toml:0.5,random:0.5" (split as the authors'
             parse_scenario_mix)
rng          "reference" (numpy's legacy MT19937: replays the authors' layouts) or "fast"
k_cap, sort  observation slots filled and whether they are distance-sorted (docs/reference-mode.md §8)
reward       pss_social | pss_only | baseline (the shipped configs), env (r_env alone) or a path
             to a run-config .toml; the returned reward is r_env + β3·r_pss − penalty·C
max_steps    episode length (truncation); default 100
density      None, or (min, max): active pedestrians drawn per episode from min..=max (docs/reference-mode.md §4.4)
pedestrians  "sfm" (the reference's social force model, the default), "orca" or "ttc" (docs/realism.md §8)
kinematics   the robot's base: None (the scenario's own: a file's [robot] kinematics, else
             "holonomic", the paper's point mass), "holonomic", "unicycle" or "diff_drive"
             with the default limits of docs/kinematics.md; a non-holonomic base appends its
             (cos θ, sin θ, v, ω) after the 115 values (before any lidar rays)
crowd        None (the paper's SFM constants) or a fitted pedestrian parameter set, a
             throng.crowd/1 file such as "assets/crowds/ucy_sfm.toml" (docs/realism.md), for a
             built-in scenario's crowd; its model replaces ``pedestrians`` unless that is given
tasks        None (a replay scenario's task rule draws each episode) or a task list, a CSV file
             of one row per episode (recording, start_time_s, start_x, start_y, goal_x, goal_y,
             time_limit_s, in the recording's metres and seconds) as ``throng eval --tasks``
             (docs/evaluation.md, "Task lists"): episode e after ``reset(seed=...)`` runs row
             e + 1, the list starting over after its last row; only with a replay scenario
protocol     None (the paper's episode rules) or a protocol profile, a throng.protocol/1 file
             such as "assets/protocols/holonomic_1p75.toml" (speed cap, collision distance,
             goal tolerance, whether a collision ends the episode, the time limit), as
             ``throng eval --protocol`` (docs/evaluation.md, "Protocol profiles"); the reward
             keeps the paper's terms, read with the profile's goal and collision
obs_frame    None or "paper" (the paper's layout, docs/reference-mode.md §8) or "ego" (the same
             115 values robot-centred and goal-aligned, docs/training.md "The ego frame"; a
             base's heading and a lidar's rays turn with it)
seed         layout seed (VecEnv: env i gets seed + 1000·i); None draws one

A scenario file sets its own crowd (each [[ped_group]]'s count), max_steps and pedestrian model,
as in ``throng eval`` and training mixes: num_npcs, density, max_steps, pedestrians and crowd are
refused with a file (in a mix they apply to its built-in scenarios only). Its
``[observation] lidar = { rays, range }`` appends ``rays`` ranges in [0, range] after the 115
values, and its envs' infos add obstacle_collisions, min_obstacle_clearance (m, to the nearest
obstacle surface) and episode_obstacle_collisions.
"""

from __future__ import annotations

import importlib.util
import os
import secrets
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native

__all__ = ["CrowdEnv", "VecEnv", "ParallelEnv", "OBS_DIM", "MAX_NPCS", "MAX_ROBOTS"]

OBS_DIM: int = _native.OBS_DIM
MAX_NPCS: int = _native.MAX_NPCS
# numpy's legacy seeding (np.random.seed) takes 32-bit seeds; the reference RNG is that stream.
_REFERENCE_SEED_LIMIT = 2**32
_SEED_STRIDE = 1000


def _observation_space(lidar: tuple[int, float] | None, base: bool = False) -> spaces.Box:
    """115 unbounded values, then a non-holonomic base's (cos θ, sin θ) in [-1, 1] and (v, ω)
    (unbounded here; its limits bound them), then a lidar's ``rays`` ranges in [0, range]
    (metres, clipped)."""
    if lidar is None and not base:
        return spaces.Box(-np.inf, np.inf, shape=(OBS_DIM,), dtype=np.float32)
    low, high = [np.full(OBS_DIM, -np.inf)], [np.full(OBS_DIM, np.inf)]
    if base:
        low.append(np.array([-1.0, -1.0, -np.inf, -np.inf]))
        high.append(np.array([1.0, 1.0, np.inf, np.inf]))
    if lidar is not None:
        rays, reach = lidar
        low.append(np.zeros(rays))
        high.append(np.full(rays, reach))
    return spaces.Box(np.concatenate(low).astype(np.float32),
                      np.concatenate(high).astype(np.float32), dtype=np.float32)


def _space_of(attrs: dict[str, Any]) -> spaces.Box:
    return _observation_space(attrs["lidar"], attrs["kinematics"] != "holonomic")


def _action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=(5,), dtype=np.float32)


def _check_int(name: str, value: Any, low: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    if value < low:
        raise ValueError(f"{name} must be at least {low}, got {value}")
    return int(value)


def _check_str(name: str, value: Any) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {type(value).__name__} {value!r}")
    return value


def _check_seed(seed: Any, rng: str, n_envs: int = 1) -> int:
    seed = _check_int("seed", seed)
    last = seed + _SEED_STRIDE * (n_envs - 1)
    limit = _REFERENCE_SEED_LIMIT if rng == "reference" else 2**64
    if last >= limit:
        what = "seed" if n_envs == 1 else f"seed + {_SEED_STRIDE}·(n_envs − 1) = {last}"
        raise ValueError(
            f"{what} exceeds the {rng} RNG's seed range [0, {limit}); use a smaller seed"
        )
    return seed


def _random_seed(rng: str, n_envs: int = 1) -> int:
    limit = _REFERENCE_SEED_LIMIT if rng == "reference" else 2**63
    return secrets.randbelow(limit - _SEED_STRIDE * (n_envs - 1))


def _optional(check, name: str, value: Any, **kw):
    """``None`` stays ``None``: Rust tells "not given" (a file's own value) from a default."""
    return None if value is None else check(name, value, **kw)


def _path_or_str(name: str, value: Any) -> str:
    return _check_str(name, os.fspath(value) if hasattr(value, "__fspath__") else value)


def _env_args(num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density, pedestrians,
              kinematics=None, crowd=None, tasks=None, protocol=None, obs_frame=None):
    """Type checks here; range and meaning checks in Rust (one message source: throng's)."""
    if density is not None:
        if not isinstance(density, (tuple, list)) or len(density) != 2:
            raise TypeError(f"density must be None or a (min, max) pair, got {density!r}")
        density = (_check_int("density min", density[0]), _check_int("density max", density[1]))
    if not isinstance(sort, (bool, np.bool_)):
        raise TypeError(f"sort must be a bool, got {type(sort).__name__} {sort!r}")
    return dict(
        num_npcs=_optional(_check_int, "num_npcs", num_npcs),
        scenario=_path_or_str("scenario", scenario),
        rng=_check_str("rng", rng),
        k_cap=_check_int("k_cap", k_cap),
        sort=bool(sort),
        reward=_path_or_str("reward", reward),
        max_steps=_optional(_check_int, "max_steps", max_steps, low=1),
        density=density,
        pedestrians=_optional(_check_str, "pedestrians", pedestrians),
        kinematics=_optional(_check_str, "kinematics", kinematics),
        crowd=None if crowd is None else _path_or_str("crowd", crowd),
        tasks=None if tasks is None else _path_or_str("tasks", tasks),
        protocol=None if protocol is None else _path_or_str("protocol", protocol),
        obs_frame=_optional(_check_str, "obs_frame", obs_frame),
    )


def _as_actions(actions: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A C-contiguous float32 array of ``shape``; a float32 array passes through uncopied.
    Non-finite values are refused in Rust (one pass over the data)."""
    try:
        arr = np.asarray(actions)
    except (TypeError, ValueError) as e:
        raise ValueError(f"action must be an array of numbers of shape {shape}: {e}") from None
    if arr.dtype.kind not in "fiu":
        raise TypeError(
            f"action dtype {arr.dtype} is not a real number type; pass float32 values in [-1, 1] "
            f"of shape {shape}"
        )
    if arr.shape != shape:
        fix = "pass a 5-vector" if len(shape) == 1 else "pass one 5-vector per env"
        raise ValueError(f"action shape {arr.shape} is not {shape}; {fix}")
    if arr.dtype != np.float32 or not arr.flags.c_contiguous:
        # A float64 beyond float32's range becomes inf, which Rust then refuses by name.
        with np.errstate(over="ignore"):
            arr = np.ascontiguousarray(arr, dtype=np.float32)
    return arr


class CrowdEnv(gym.Env):
    """One crowd-navigation episode at a time (the authors' ``make_social_nav_env``), 115-d
    observation (docs/reference-mode.md §8; 115 + rays with a scenario file's lidar), 5-d action in [-1, 1]
    (docs/reference-mode.md §2), Gymnasium's 5-tuple.

    ``reset(seed=s)`` reseeds the layout stream; ``reset()`` continues it, as consecutive
    resets of the reference do. The info dict holds the authors' keys (collisions,
    goal_reached, freezing, ego_velocity, min_dist_to_npc, dist_to_goal, active_npc_count,
    TimeLimit.truncated, episode_*, r_ext = r_env, r_int = β3·r_pss, r_pss, beta3, r_cost) plus
    r_env's terms (r_env_time, r_env_distance, r_env_goal, r_env_collision) and phi (Φ);
    a scenario file adds obstacle_collisions, min_obstacle_clearance and
    episode_obstacle_collisions. β3 runs on this env's own step count (``total_steps``), as a
    one-env VecEnv's would.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        num_npcs: int | None = None,
        scenario: str | os.PathLike = "random",
        rng: str = "reference",
        k_cap: int = 16,
        sort: bool = True,
        reward: str = "pss_social",
        max_steps: int | None = None,
        density: tuple[int, int] | None = None,
        pedestrians: str | None = None,
        seed: int | None = None,
        render_mode: str | None = None,
        kinematics: str | None = None,
        crowd: str | os.PathLike | None = None,
        tasks: str | os.PathLike | None = None,
        protocol: str | os.PathLike | None = None,
        obs_frame: str | None = None,
    ):
        super().__init__()
        if render_mode is not None:
            raise ValueError(
                f"throng.CrowdEnv has no render mode {render_mode!r}; record episodes with "
                "`throng record` (Rerun) instead"
            )
        args = _env_args(num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density,
                         pedestrians, kinematics, crowd, tasks, protocol, obs_frame)
        seed = _random_seed(args["rng"]) if seed is None else _check_seed(seed, args["rng"])
        self._rng = args["rng"]
        self._native = _native.CrowdEnv(args, seed)
        self._started = False
        self._attrs: dict[str, Any] = self._native.attrs()
        self.observation_space = _space_of(self._attrs)
        self.action_space = _action_space()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            seed = _check_seed(seed, self._rng)
        self._started = True
        return self._native.reset(seed)

    def step(self, action):
        if not self._started:
            # Before the first reset every agent sits at the origin: refuse, as Gymnasium does.
            raise gym.error.ResetNeeded("call reset() before step()")
        return self._native.step(_as_actions(action, (5,)))

    @property
    def active_npc_count(self) -> int:
        """Active pedestrians this episode."""
        return self._native.active_npc_count

    @property
    def scenario(self) -> str:
        """The built-in scenario's name or the scenario file's path."""
        return self._attrs["scenario"]

    @property
    def lidar(self) -> tuple[int, float] | None:
        """A scenario file's lidar as (rays, range in m), or None."""
        return self._attrs["lidar"]

    @property
    def kinematics(self) -> str:
        """The robot's base: "holonomic", "unicycle" or "diff_drive"."""
        return self._attrs["kinematics"]

    @property
    def total_steps(self) -> int:
        """Steps since construction; β3's schedule runs on it."""
        return self._native.total_steps

    @total_steps.setter
    def total_steps(self, steps: int) -> None:
        self._native.total_steps = _check_int("total_steps", steps)

    def positions(self) -> np.ndarray:
        """(1 + num_npcs, 2): robot, then every pedestrian slot (inactive ones parked far away)."""
        return np.asarray(self._native.positions(), dtype=np.float32)

    def goals(self) -> np.ndarray:
        """Goals, in the order of ``positions()``."""
        return np.asarray(self._native.goals(), dtype=np.float32)

    def obstacles(self) -> list[dict]:
        """A scenario file's static obstacles in file order, then its arena walls (``walls =
        true``), as the file writes them, m and rad: ``{"kind": "circle", "center", "radius"}``,
        ``{"kind": "box", "center", "half_extents", "angle"}`` or ``{"kind": "polyline",
        "points", "closed"}`` (walls: open two-point polylines). Empty without a file."""
        return self._native.obstacles()


_sb3_checked = False


def _register_with_sb3() -> None:
    """Make ``isinstance(venv, stable_baselines3...VecEnv)`` true when SB3 is installed, so
    ``PPO(..., env=throng.VecEnv(...))`` uses it as is. One implementation either way: CI
    tests it without torch."""
    global _sb3_checked
    if _sb3_checked:
        return
    _sb3_checked = True
    if importlib.util.find_spec("stable_baselines3") is None:
        return
    from stable_baselines3.common.vec_env import VecEnv as Sb3VecEnv

    Sb3VecEnv.register(VecEnv)


class VecEnv:
    """``n_envs`` envs stepped in parallel by throng's rayon VecEnv, with Stable-Baselines3's
    ``VecEnv`` interface and semantics: ``step_async``/``step_wait``, auto-reset of done envs
    with ``infos[i]["terminal_observation"]`` and ``"TimeLimit.truncated"``, ``seed`` applied
    at the next ``reset``. Observations come back as one ``(n_envs, obs_dim)`` float32 array
    per step (obs_dim = 115, plus a scenario file's lidar rays: every scenario of a mix needs the
    same), written by Rust (no per-env arrays); the GIL is released while Rust steps.

    The reward is r_train = r_env + β3·r_pss − penalty·C with β3 on the global step count
    (``total_steps``, reset by ``reset()``), as the authors' PSSSocialGlobalVecWrapper.
    ``threads``: worker threads (None: one per core). Options as ``CrowdEnv``;
    ``VecEnv.training()`` gives the authors' training setup.
    """

    def __init__(
        self,
        n_envs: int = 64,
        num_npcs: int | None = None,
        scenario: str | os.PathLike = "random",
        rng: str = "reference",
        k_cap: int = 16,
        sort: bool = True,
        reward: str = "pss_social",
        max_steps: int | None = None,
        density: tuple[int, int] | None = None,
        pedestrians: str | None = None,
        seed: int | None = None,
        threads: int | None = None,
        kinematics: str | None = None,
        crowd: str | os.PathLike | None = None,
        tasks: str | os.PathLike | None = None,
        protocol: str | os.PathLike | None = None,
        obs_frame: str | None = None,
    ):
        n_envs = _check_int("n_envs", n_envs, low=1)
        args = _env_args(num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density,
                         pedestrians, kinematics, crowd, tasks, protocol, obs_frame)
        if threads is not None:
            threads = _check_int("threads", threads, low=1)
        self._rng = args["rng"]
        if seed is None:
            seed = _random_seed(self._rng, n_envs)
        seed = _check_seed(seed, self._rng, n_envs)
        self._native = _native.VecEnv(n_envs, args, seed, threads)
        self._config = dict(args)
        # Per env, as it runs: a scenario file's own crowd, steps and model; a file's path.
        self._attrs: list[dict[str, Any]] = self._native.attrs()
        self._pending_seed: int | None = None
        self._actions: np.ndarray | None = None
        self._started = False
        self.num_envs = n_envs
        self.observation_space = _space_of(self._attrs[0])
        self.action_space = _action_space()
        self.render_mode = None
        self.metadata = {"render_modes": []}
        self.reset_infos: list[dict[str, Any]] = [{} for _ in range(n_envs)]
        self._seeds: list[int | None] = [None] * n_envs
        self._options: list[dict[str, Any]] = [{} for _ in range(n_envs)]
        _register_with_sb3()

    @classmethod
    def training(cls, n_envs: int = 64, reward: str = "pss_social", seed: int | None = None,
                 threads: int | None = None, rng: str = "fast",
                 crowd: str | os.PathLike | None = None,
                 obs_frame: str | None = None) -> VecEnv:
        """The authors' training envs (run_social.py, docs/reference-mode.md §4.4–4.5): 16 slots with
        N ~ U{11..16} active per episode, ``random:0.5,circle:0.5``. ``rng="fast"``: one stream
        per env, as throng's own trainer (the authors' envs shared numpy's global stream).
        ``crowd``: a fitted pedestrian parameter set, as ``[train] crowd`` (docs/training.md);
        ``obs_frame``: "ego" for the ego frame, as ``[obs] frame`` (docs/training.md)."""
        return cls(n_envs, num_npcs=16, density=(11, 16), scenario="random:0.5,circle:0.5",
                   reward=reward, seed=seed, threads=threads, rng=rng, crowd=crowd,
                   obs_frame=obs_frame)

    # -- SB3 VecEnv interface ---------------------------------------------------------------
    def reset(self) -> np.ndarray:
        if self._pending_seed is not None:
            self._native.reseed(self._pending_seed)
            self._pending_seed = None
        obs, self.reset_infos = self._native.reset()
        self._actions = None
        self._started = True
        self._seeds = [None] * self.num_envs
        self._options = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        if not self._started:
            raise RuntimeError("call reset() before step_async(); SB3 does so in learn()")
        self._actions = _as_actions(actions, (self.num_envs, 5))

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() needs a step_async(actions) first")
        actions, self._actions = self._actions, None
        return self._native.step(actions)

    def step(self, actions: np.ndarray):
        self.step_async(actions)
        return self.step_wait()

    def seed(self, seed: int | None = None) -> list[int]:
        """Env i's layout stream gets ``seed + 1000·i`` (run_social's factories) at the next
        reset; None draws a seed."""
        seed = _random_seed(self._rng, self.num_envs) if seed is None else seed
        self._pending_seed = _check_seed(seed, self._rng, self.num_envs)
        self._seeds = [self._pending_seed + _SEED_STRIDE * i for i in range(self.num_envs)]
        return list(self._seeds)

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        opts = options if isinstance(options, list) else [options]
        if any(o for o in opts):
            raise ValueError(f"throng.VecEnv takes no reset options, got {options!r}")

    def close(self) -> None:
        pass

    def _get_indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            indices = [indices]
        out = [int(i) for i in indices]
        for i in out:
            if not -self.num_envs <= i < self.num_envs:
                raise IndexError(f"env index {i} is out of range for {self.num_envs} envs")
        return out

    _ATTRS = ("render_mode", "active_npc_count", "scenario", "num_npcs", "rng", "k_cap", "sort",
              "reward", "max_steps", "density", "pedestrians", "lidar", "kinematics",
              "observation_space",
              "action_space")

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        idx = self._get_indices(indices)
        if attr_name == "active_npc_count":
            values = self._native.active_npc_counts()
        elif attr_name in self._attrs[0]:
            values = [a[attr_name] for a in self._attrs]
        elif attr_name == "render_mode":
            values = [None] * self.num_envs
        elif attr_name in ("observation_space", "action_space"):
            values = [getattr(self, attr_name)] * self.num_envs
        elif attr_name in self._config:
            values = [self._config[attr_name]] * self.num_envs
        else:
            raise AttributeError(
                f"throng.VecEnv envs have no attribute {attr_name!r}; available: "
                + ", ".join(self._ATTRS)
            )
        return [values[i] for i in idx]

    def has_attr(self, attr_name: str) -> bool:
        return attr_name in self._ATTRS

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(
            f"cannot set {attr_name!r}: throng.VecEnv envs are configured at construction; "
            "build a new VecEnv with the option instead"
        )

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        raise AttributeError(
            f"throng.VecEnv envs have no Python methods to call ({method_name!r}); use "
            "get_attr for active_npc_count / scenario, or throng.CrowdEnv for one env"
        )

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def get_images(self) -> list[None]:
        return [None] * self.num_envs

    def render(self, mode: str | None = None) -> None:
        return None

    def getattr_depth_check(self, name: str, already_found: bool) -> str | None:
        if hasattr(self, name) and already_found:
            return f"{type(self).__module__}.{type(self).__name__}"
        return None

    @property
    def unwrapped(self) -> VecEnv:
        return self

    # -- throng extras ----------------------------------------------------------------------
    @property
    def total_steps(self) -> int:
        """Global transition count (β3's schedule), reset to 0 by ``reset()``."""
        return self._native.total_steps

    @total_steps.setter
    def total_steps(self, steps: int) -> None:
        self._native.total_steps = _check_int("total_steps", steps)

    @property
    def threads(self) -> int:
        """Worker threads stepping the envs."""
        return self._native.threads


if "throng/Crowd-v0" not in gym.registry:
    gym.register(id="throng/Crowd-v0", entry_point="throng:CrowdEnv")


from .parallel import MAX_ROBOTS, ParallelEnv  # noqa: E402  (uses the helpers above)
