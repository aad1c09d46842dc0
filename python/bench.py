"""Env-steps/s from Python with random actions, side by side in one run:

  throng.VecEnv(64)      this package (Rust VecEnv behind SB3's interface, GIL released)
  throng.CrowdEnv        one env through the Gymnasium API
  throng bench env       the Rust VecEnv / single env without Python (`cargo run --release`)
  reference              the authors' make_social_nav_env, one env in this process, when
                         --reference points at a checkout of their repository (it needs
                         pettingzoo 1.24 with MPE, gymnasium, numpy; numba if installed)
  SB3 PPO                end to end (--sb3): throng.VecEnv(64) with the paper's PPO settings
                         (256 steps per env), and throng vs the reference with one small
                         rollout (4 envs × 256) each

Run from the repository root:  python3 python/bench.py [--densities 21] [--seconds 3] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

# `python3 python/bench.py` puts python/ first on sys.path, where the source package lacks the
# compiled extension unless `maturin develop` put it there: prefer the installed package then.
_here = Path(__file__).resolve().parent
if not any(_here.joinpath("throng").glob("_native*")):
    sys.path = [p for p in sys.path if Path(p or ".").resolve() != _here]

import throng  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
# NOTE: the reference column and its ratio appear only when --reference times the authors' env in
# this same run: a ratio against a figure from another run is not printed.


def measure(seconds: float, batch) -> float:
    """Steps/s of repeated `batch()` calls (each returns its step count) after a warm-up."""
    warm = time.perf_counter()
    while time.perf_counter() - warm < min(0.5, seconds * 0.1):
        batch()
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        steps += batch()
    return steps / (time.perf_counter() - start)


def bench_vec(n: int, n_envs: int, seconds: float, threads: int | None) -> float:
    venv = throng.VecEnv(n_envs, num_npcs=n, seed=42, threads=threads)
    venv.reset()
    # Random actions drawn up front: the figure is the env's, not numpy's RNG.
    pool = np.random.default_rng(7).uniform(-1, 1, (256, n_envs, 5)).astype(np.float32)
    k = 0

    def batch():
        nonlocal k
        for _ in range(16):
            venv.step_async(pool[k % 256])
            venv.step_wait()
            k += 1
        return 16 * n_envs

    return measure(seconds, batch)


def bench_single(n: int, seconds: float) -> float:
    env = throng.CrowdEnv(num_npcs=n, seed=42)
    env.reset()
    pool = np.random.default_rng(7).uniform(-1, 1, (4096, 5)).astype(np.float32)
    k = 0

    def batch():
        nonlocal k
        for _ in range(256):
            _, _, term, trunc, _ = env.step(pool[k % 4096])
            k += 1
            if term or trunc:
                env.reset()
        return 256

    return measure(seconds, batch)


def bench_rust(densities: list[int], n_envs: int, seconds: float) -> dict:
    cmd = ["cargo", "run", "--release", "--quiet", "--", "bench", "env", "--json",
           "--densities", ",".join(map(str, densities)), "--n-envs", str(n_envs),
           "--seconds", str(seconds)]
    out = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_reference(path: Path, n: int, seconds: float) -> float:
    env = reference_env(path, n)
    np.random.seed(42)
    env.reset()
    rng = np.random.default_rng(7)

    def batch():
        for _ in range(20):
            _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 5).astype(np.float32))
            if term or trunc:
                env.reset()
        return 20

    return measure(seconds, batch)


def reference_env(path: Path, n: int, density: tuple[int, int] | None = None):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))
    import env_social_nav  # the authors' module

    if density is None:
        return env_social_nav.make_social_nav_env(num_npcs=n, scenario="random", max_cycles=100)
    return env_social_nav.make_social_nav_env(
        num_npcs=n, scenario="random", max_cycles=100, randomize_density=True,
        min_active_npcs=density[0], max_active_npcs=density[1])


def bench_sb3(venv, n_steps: int, updates: int = 1) -> dict:
    """SB3 PPO end to end (rollout + update) with the paper's settings but ``n_steps``."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecNormalize

    class RolloutTimer(BaseCallback):
        """Seconds spent collecting rollouts (env steps + policy inference); the rest is the
        torch update."""

        seconds = 0.0

        def _on_rollout_start(self) -> None:
            self.t0 = time.perf_counter()

        def _on_rollout_end(self) -> None:
            self.seconds += time.perf_counter() - self.t0

        def _on_step(self) -> bool:
            return True

    venv = VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=10.0)
    model = PPO("MlpPolicy", venv, n_steps=n_steps, batch_size=256, n_epochs=5,
                learning_rate=3e-4, ent_coef=0.01, seed=0, device="cpu")
    steps = n_steps * venv.num_envs * updates
    timer = RolloutTimer()
    start = time.perf_counter()
    model.learn(steps, callback=timer)
    secs = time.perf_counter() - start
    return {"n_envs": venv.num_envs, "n_steps": n_steps, "env_steps": steps, "seconds": secs,
            "rollout_s": timer.seconds, "update_s": secs - timer.seconds,
            "env_steps_per_s": steps / secs}


def bench_sb3_all(n_envs: int, reference: Path | None, n_steps: int = 256) -> dict:
    from stable_baselines3.common.vec_env import DummyVecEnv

    out = {
        # The paper's settings with 256 steps per env instead of 2048: rollout and update both
        # scale with the sample count, so the steps/s are the paper's at 1/8 of the time.
        f"throng_vec{n_envs}": bench_sb3(throng.VecEnv.training(n_envs, seed=0), n_steps),
        # A small rollout, the same on both envs (4 × 256, 1 update): like for like.
        "throng_vec4_small": bench_sb3(throng.VecEnv.training(4, seed=0), 256),
    }
    if reference is not None:
        ref = DummyVecEnv([lambda: reference_env(reference, 16, (11, 16)) for _ in range(4)])
        out["reference_dummy4_small"] = bench_sb3(ref, 256)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--densities", default="21", help="comma-separated N (default 21)")
    p.add_argument("--n-envs", type=int, default=64)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--threads", type=int, default=None, help="VecEnv threads (default: cores)")
    p.add_argument("--reference", type=Path, help="checkout of the authors' PSS-Social repo")
    p.add_argument("--no-rust", action="store_true", help="skip `throng bench env`")
    p.add_argument("--sb3", action="store_true", help="also time SB3 PPO end to end")
    p.add_argument("--json", action="store_true")
    a = p.parse_args()
    densities = [int(x) for x in a.densities.split(",")]

    rows = {}
    rust = None if a.no_rust else bench_rust(densities, a.n_envs, a.seconds)
    for n in densities:
        row = {
            "python_vec": bench_vec(n, a.n_envs, a.seconds, a.threads),
            "python_single": bench_single(n, a.seconds),
        }
        if rust is not None:
            row["rust_vec"] = rust["env_steps_per_s"][f"vec{a.n_envs}"][str(n)]
            row["rust_single"] = rust["env_steps_per_s"]["single_thread"][str(n)]
        if a.reference is not None:
            row["reference"] = bench_reference(a.reference, n, a.seconds)
            row["reference_source"] = "measured"
        rows[n] = row
    result = {"n_envs": a.n_envs, "threads": throng.VecEnv(1, num_npcs=1).threads
              if a.threads is None else a.threads, "env_steps_per_s": rows}
    if a.sb3:
        result["sb3_ppo"] = bench_sb3_all(a.n_envs, a.reference)

    if a.json:
        print(json.dumps(result))
        return
    print(f"env-steps/s, random scenario, random actions, VecEnv × {a.n_envs} on "
          f"{result['threads']} threads")
    print(f"{'N':>3} {'py VecEnv':>11} {'rust VecEnv':>12} {'py/rust':>8} {'py CrowdEnv':>12} "
          f"{'rust 1 thr':>11} {'reference':>10} {'py Vec ÷ ref':>13}")
    for n, r in rows.items():
        rv = r.get("rust_vec")
        ref = r.get("reference")
        print(f"{n:>3} {r['python_vec']:>11,.0f} {rv or float('nan'):>12,.0f} "
              f"{(r['python_vec'] / rv) if rv else float('nan'):>8.2f} "
              f"{r['python_single']:>12,.0f} {r.get('rust_single', float('nan')):>11,.0f} "
              f"{ref or float('nan'):>10,.0f} "
              f"{(r['python_vec'] / ref) if ref else float('nan'):>12,.0f}×")
        if ref is not None:
            print(f"    reference: {r['reference_source']}")
    for name, r in result.get("sb3_ppo", {}).items():
        print(f"SB3 PPO {name} ({r['n_envs']} envs × {r['n_steps']} steps): "
              f"{r['env_steps_per_s']:,.0f} env-steps/s end to end ({r['seconds']:.1f} s: "
              f"rollout {r['rollout_s']:.1f} s, update {r['update_s']:.1f} s)")

if __name__ == "__main__":
    main()
