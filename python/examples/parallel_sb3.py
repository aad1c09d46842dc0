"""SB3 PPO on throng.ParallelEnv through SuperSuit's vector wrapper: one policy shared by every
robot, each robot a column of the vector env (docs/multi-robot.md).

    pip install stable-baselines3 supersuit
    python python/examples/parallel_sb3.py

SuperSuit's vector env needs every robot in every step. ``TeamPadding`` keeps a finished
robot's column until its team's episode ends, with zero observations and rewards (SuperSuit's
"black death"), and ends every column when the last robot finishes.
"""

from __future__ import annotations

import numpy as np
from pettingzoo.utils.wrappers import BaseParallelWrapper

import throng


class TeamPadding(BaseParallelWrapper):
    """Every robot in every step until the team's episode is over (see the module doc)."""

    def reset(self, seed=None, options=None):
        obs, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.possible_agents)
        return obs, infos

    def step(self, actions):
        obs, rew, term, trunc, infos = self.env.step({a: actions[a] for a in self.env.agents})
        over = not self.env.agents
        for a in self.agents:
            if a not in obs:  # finished before this step
                obs[a] = np.zeros(self.observation_space(a).shape, np.float32)
                rew[a], term[a], trunc[a], infos[a] = 0.0, over, False, {}
        if over:
            self.agents = []
        return obs, rew, term, trunc, infos


def vec_env(robots: int = 2, seed: int = 0):
    """The robots of one ParallelEnv as the columns of a SuperSuit vector env."""
    import supersuit as ss

    env = TeamPadding(throng.ParallelEnv(robots=robots, num_npcs=11, seed=seed))
    return ss.pettingzoo_env_to_vec_env_v1(env)


def train(robots: int = 2, steps: int = 2048, seed: int = 0):
    import supersuit as ss
    from stable_baselines3 import PPO

    venv = ss.concat_vec_envs_v1(vec_env(robots, seed), 1, num_cpus=0, base_class="stable_baselines3")
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=1, seed=seed)
    model.learn(total_timesteps=steps)
    return model


if __name__ == "__main__":
    train()
