"""Why throng's shipped PSS_Social jerk is above the paper's (docs/reference-mode.md §14 T6): per agent and seed,
the jerk of the run's best/ and final/ checkpoints (test protocol, mean over N = 11..23) beside
the policy entropy at the update each was saved (metrics.csv; the diagonal Gaussian's entropy is
5·(½ + ½ ln 2π) + Σ log σ, so it tracks log σ) and the step it was saved at.
Writes assets/results/jerk.csv. Usage: python3 assets/results/jerk.py [RUNS_ROOT]
(RUNS_ROOT holds pss_social/…, baseline/…, pss_only/… run folders; default runs/ with the
folders regenerate.sh used)."""
import csv
import statistics
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).parents[2]
RUNS = {"pss_social": "pss_social14", "baseline": "baseline", "pss_only": "pss_only"}
PAPER = {"pss_social": ("PSS_Social", "results_random.csv"),
         "baseline": ("Baseline", "pss_ablation_random_results.csv"),
         "pss_only": ("PSS_Only_V0", "pss_ablation_random_results.csv")}


def rows(p):
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def entropy_at(metrics, step):
    """Entropy of the first update whose cumulative timesteps reach `step`."""
    for r in metrics:
        if int(r["timesteps"]) >= step:
            return float(r["entropy"])
    return float(metrics[-1]["entropy"])


def main(runs_root):
    out = []
    for agent, folder in RUNS.items():
        name, paper_csv = PAPER[agent]
        paper = [r for r in rows(ROOT / "tests/data" / paper_csv) if r["agent"] == name]
        for s in (9, 10, 42, 123, 456):
            run = runs_root / folder / f"seed_{s}"
            metrics = rows(ROOT / f"assets/results/{agent}/training_seed{s}.csv")
            rec = {"agent": name, "seed": s}
            for c in ("best", "final"):
                test = rows(ROOT / f"assets/results/{agent}/test_seed{s}_{c}.csv")
                rec[f"jerk_{c}"] = f"{statistics.mean(float(r['avg_jerk']) for r in test):.4f}"
                step = None
                meta = run / c / "checkpoint.toml"
                if meta.exists():
                    step = tomllib.loads(meta.read_text())["num_timesteps"]
                rec[f"step_{c}"] = step if step is not None else ""
                rec[f"entropy_{c}"] = f"{entropy_at(metrics, step):.3f}" if step else ""
            rec["jerk_paper"] = f"{statistics.mean(float(r['avg_jerk']) for r in paper if r['seed'] == str(s)):.4f}"
            out.append(rec)
    with open(ROOT / "assets/results/jerk.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(out)
    for r in out:
        print(r)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "runs")
