"""``throng.ParallelEnv``: K robots (1 ≤ K ≤ 8) in one crowd behind PettingZoo's Parallel API
(docs/multi-robot.md).

Agents are ``"robot_0"`` … ``"robot_{K-1}"``; each observes the pedestrians and the other
robots still in the episode (they fill the k-nearest slots and the crowd summaries as agents,
the 115-value layout unchanged), gets its own reward, termination and truncation, and is
removed from ``agents`` once it has finished (parked: no longer acting, observed or collided
with). The episode ends when every robot has finished or at the step limit. With K = 1 the
env is ``throng.CrowdEnv`` step for step. Options as ``CrowdEnv``, plus ``robots``; several
robots need a built-in scenario, the holonomic base and no lidar. Infos hold ``CrowdEnv``'s
keys (``collisions`` counts pedestrians only) plus ``robot_collisions``,
``episode_robot_collisions`` and ``min_dist_to_robot``.
"""

from __future__ import annotations

import functools
import importlib.util
import os
from typing import Any

import numpy as np

from . import _native

if importlib.util.find_spec("pettingzoo") is not None:
    from pettingzoo.utils.env import ParallelEnv as _Base
else:  # PettingZoo is optional: the class keeps its interface without the base class.
    _Base = object

MAX_ROBOTS: int = _native.MAX_ROBOTS


def _agent_index(name: Any, k: int) -> int:
    if isinstance(name, str) and name.startswith("robot_") and name[6:].isdigit():
        i = int(name[6:])
        if i < k and name == f"robot_{i}":
            return i
    raise ValueError(
        f"unknown agent {name!r}; the agents are robot_0 … robot_{k - 1} (env.possible_agents)"
    )


class ParallelEnv(_Base):
    """K robots in one crowd, PettingZoo's ``ParallelEnv``: ``reset(seed, options)`` returns
    ``(observations, infos)`` and ``step(actions)`` ``(observations, rewards, terminations,
    truncations, infos)``, dicts keyed by agent; ``actions`` must hold one 5-vector in
    [-1, 1] for each agent in ``agents``, else a ``ValueError`` names the agent."""

    metadata = {"render_modes": [], "name": "throng_parallel_v0", "is_parallelizable": True}

    def __init__(
        self,
        robots: int = 2,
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
        protocol: str | os.PathLike | None = None,
        obs_frame: str | None = None,
    ):
        from . import _check_int, _check_seed, _env_args, _random_seed, _space_of

        if render_mode is not None:
            raise ValueError(
                f"throng.ParallelEnv has no render mode {render_mode!r}; record episodes with "
                "`throng record` (Rerun) instead"
            )
        robots = _check_int("robots", robots)
        args = _env_args(num_npcs, scenario, rng, k_cap, sort, reward, max_steps, density,
                         pedestrians, kinematics, crowd, None, protocol, obs_frame)
        seed = _random_seed(args["rng"]) if seed is None else _check_seed(seed, args["rng"])
        self._rng = args["rng"]
        self._native = _native.MultiEnv(args, robots, seed)
        self._space = _space_of(self._native.attrs())
        self.possible_agents = [f"robot_{i}" for i in range(robots)]
        self.agents: list[str] = []
        self.render_mode = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str):
        from gymnasium import spaces

        _agent_index(agent, len(self.possible_agents))
        s = self._space
        return spaces.Box(s.low, s.high, dtype=np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str):
        from . import _action_space

        _agent_index(agent, len(self.possible_agents))
        return _action_space()

    def reset(self, seed: int | None = None, options: dict | None = None):
        from . import _check_seed

        if seed is not None:
            seed = _check_seed(seed, self._rng)
        obs, info = self._native.reset(seed)
        self.agents = list(self.possible_agents)
        return (
            dict(zip(self.agents, obs)),
            {a: dict(info, robot=i) for i, a in enumerate(self.agents)},
        )

    def step(self, actions: dict):
        from . import _as_actions

        if not self.agents:
            raise ValueError("no agent is in the episode; call reset() before step()")
        if not isinstance(actions, dict):
            raise ValueError(
                f"actions must be a dict from agent to 5-vector, got {type(actions).__name__}"
            )
        k = len(self.possible_agents)
        pairs = []
        for name, a in actions.items():
            i = _agent_index(name, k)
            if name not in self.agents:
                raise ValueError(f"agent {name!r} has finished this episode; give actions only "
                                 "for env.agents")
            try:
                arr = _as_actions(a, (5,))
            except (TypeError, ValueError) as e:
                raise ValueError(f"agent {name!r}: {e}") from None
            if not np.isfinite(arr).all():
                raise ValueError(f"agent {name!r}: action {arr.tolist()} has a non-finite value; "
                                 "actions must be finite numbers, normally in [-1, 1]")
            pairs.append((i, arr))
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"no action for agent {missing[0]!r}; give one for each of "
                             f"env.agents ({', '.join(self.agents)})")
        out = self._native.step(pairs)
        obs, rew, term, trunc, infos = {}, {}, {}, {}, {}
        for i, o, r, te, tr, info in out:
            a = f"robot_{i}"
            obs[a], rew[a], term[a], trunc[a], infos[a] = o, float(r), bool(te), bool(tr), info
        self.agents = [a for a in self.agents if not (term[a] or trunc[a])]
        return obs, rew, term, trunc, infos

    def render(self) -> None:
        return None

    def close(self) -> None:
        pass

    @property
    def total_steps(self) -> int:
        """Robot transitions since construction; β3's schedule runs on it."""
        return self._native.total_steps

    def bodies(self) -> dict[str, tuple[float, float, float, float]]:
        """Per agent: (x, y, goal x, goal y), m (a finished robot sits at its parking spot)."""
        return dict(zip(self.possible_agents, self._native.bodies()))
