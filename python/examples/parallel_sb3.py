"""SB3 PPO on throng.ParallelEnv through SuperSuit's vector wrapper: one policy shared by every
robot, each robot a column of the vector env (docs/multi-robot.md).

    pip install stable-baselines3 supersuit
    python python/examples/parallel_sb3.py
"""

from __future__ import annotations

import supersuit as ss
from stable_baselines3 import PPO

import throng


def train(robots: int = 2, steps: int = 2048, seed: int = 0) -> PPO:
    env = throng.ParallelEnv(robots=robots, num_npcs=11, seed=seed)
    # a finished robot leaves `agents`; the black-death wrapper keeps its column with zeros
    env = ss.black_death_v3(env)
    venv = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(venv, 1, num_cpus=0, base_class="stable_baselines3")
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=1, seed=seed)
    model.learn(total_timesteps=steps)
    return model


if __name__ == "__main__":
    train()
