"""Checks a `throng reproduce` output folder: the authors' three CSV schemas (tests/data), each
row at the expected episode count, summary.csv's columns and a non-empty REPORT.md.

usage: python3 tools/check_reproduce_schemas.py OUT [EPISODES]
"""
import csv
import sys
from pathlib import Path

out = Path(sys.argv[1])
episodes = sys.argv[2] if len(sys.argv) > 2 else "5"
for name in ["results_random.csv", "pss_ablation_random_results.csv", "kcap_ablation_random.csv"]:
    ours = next(csv.reader(open(out / name)))
    theirs = next(csv.reader(open(Path("tests/data") / name)))
    assert ours == theirs, f"{name}: columns {ours} != the authors' {theirs}"
    rows = list(csv.DictReader(open(out / name)))
    assert rows and all(r["num_episodes"] == episodes for r in rows), f"{name}: {len(rows)} rows"
summary = list(csv.DictReader(open(out / "summary.csv")))
assert list(summary[0]) == ["agent", "condition", "density", "metric", "mean", "std", "paper_mean", "paper_std"]
assert (out / "REPORT.md").stat().st_size > 0
print(f"reproduce: schemas ok, {len(summary)} summary rows")
