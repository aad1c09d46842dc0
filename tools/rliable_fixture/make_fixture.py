"""Writes tests/data/rliable_fixture.json: fixed score arrays and what rliable computes on them
(point estimates of its aggregates and the probability of improvement, and their 95 %
stratified-bootstrap percentile intervals), the oracle of tests/statistics_match_rliable.rs.

  python3 -m venv /tmp/rl && /tmp/rl/bin/pip install "pandas<3" rliable==1.2.0
  /tmp/rl/bin/python tools/rliable_fixture/make_fixture.py      (from the repository root)

(rliable 1.2.0's bootstrap goes through `arch`, which does not import with pandas 3.)
"""
import json
from pathlib import Path

import numpy as np
from rliable import library as rly
from rliable import metrics

rng = np.random.default_rng(20261220)
# rliable's bootstrap draws from numpy's global stream: seeded, a regenerated fixture is this one
np.random.seed(20261220)
# (runs, tasks) arrays like throng's: 5 seeds × 3 or 4 densities of rates in [0, 1], one with ties.
cases = {
    "a": np.clip(rng.normal(0.9, 0.05, size=(5, 3)), 0, 1).round(2),
    "b": np.clip(rng.normal(0.8, 0.1, size=(5, 3)), 0, 1).round(2),
    "c": np.clip(rng.normal(0.6, 0.2, size=(5, 4)), 0, 1).round(2),
    "d": np.clip(rng.normal(0.6, 0.2, size=(5, 4)), 0, 1).round(2),
}
cases["ties"] = np.array([[0.9, 0.5], [0.9, 0.5], [0.8, 0.6], [0.9, 0.5], [0.7, 0.5]])
reps = 50_000
aggregates = {
    "mean": metrics.aggregate_mean,
    "median": metrics.aggregate_median,
    "iqm": metrics.aggregate_iqm,
    "optimality_gap": metrics.aggregate_optimality_gap,
}
out = {"reps": reps, "confidence": 0.95, "scores": {}, "aggregates": {}, "improvement": {}}
for name, s in cases.items():
    out["scores"][name] = s.tolist()
    point, ci = rly.get_interval_estimates({name: s}, lambda x: np.array([f(x) for f in aggregates.values()]), reps=reps)
    out["aggregates"][name] = {
        k: {"estimate": float(point[name][i]), "low": float(ci[name][0][i]), "high": float(ci[name][1][i])}
        for i, k in enumerate(aggregates)
    }
for x, y in [("a", "b"), ("b", "a"), ("c", "d"), ("ties", "ties")]:
    pairs = {f"{x}>{y}": (cases[x], cases[y])}
    point, ci = rly.get_interval_estimates(pairs, metrics.probability_of_improvement, reps=reps)
    k = f"{x}>{y}"
    out["improvement"][k] = {"x": x, "y": y, "estimate": float(np.ravel(point[k])[0]), "low": float(np.ravel(ci[k])[0]), "high": float(np.ravel(ci[k])[1])}
Path("tests/data/rliable_fixture.json").write_text(json.dumps(out, indent=1) + "\n")
print("wrote tests/data/rliable_fixture.json")
