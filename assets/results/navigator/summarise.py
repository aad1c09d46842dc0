"""Summarises assets/results/navigator/ (regenerate.sh): results.csv, summary.md and
operating_range_curve.csv (the figure's points) from the eval folders' per_seed.csv.

A run is one model seed of a learned agent (on its own layout seed) or one layout seed of an
oracle; its score on a scene is its safe success rate over the seed's episodes. P(X > Y) on one
scene is rliable's probability of improvement on one task (docs/evaluation.md "Interval
estimates": the Mann-Whitney statistic over n_x n_y, ties half), its 95 % interval the percentile
interval of a stratified bootstrap (each agent's runs resampled with replacement), 20,000
resamples from numpy's PCG64 seeded with 0, so the same CSVs give the same intervals.

    python3 assets/results/navigator/summarise.py assets/results/navigator SCENE...
"""
import csv
import glob
import os
import sys

import numpy as np

out = sys.argv[1]
scenes = sys.argv[2:]
NAV = "PSS_Nav"
ORDER = ["PSS_Nav", "PSS_Nav_crowds", "PSS_Nav_range", "PSS_Nav_ego", "PSS_Social_ego", "PSS_Social", "ORCA", "MPC", "PSS_Nav_unicycle", "ORCA_unicycle"]


def read(folder):
    """{agent: {density: [safe success per run]}} from a folder's per_seed.csv."""
    d = {}
    path = os.path.join(folder, "per_seed.csv")
    if not os.path.exists(path):
        return d
    for r in csv.DictReader(open(path)):
        d.setdefault(r["agent"], {}).setdefault(int(r["density"]), []).append(
            float(r["safe_success_rate"])
        )
    return d


def merged(kind):
    """The ego and paper runs of one evaluation folder, merged by agent."""
    d = {}
    for frame in ("ego", "paper", "unicycle"):
        d.update(read(os.path.join(out, f"heldout_{frame}", *kind)))
    return d


def p_improve(x, y):
    x, y = np.asarray(x)[:, None], np.asarray(y)[None, :]
    return float(((x > y) + 0.5 * (x == y)).mean())


def interval(x, y, reps=20000):
    rng = np.random.Generator(np.random.PCG64(0))
    x, y = np.asarray(x), np.asarray(y)
    xs = x[rng.integers(0, len(x), (reps, len(x)))]
    ys = y[rng.integers(0, len(y), (reps, len(y)))]
    p = ((xs[:, :, None] > ys[:, None, :]) + 0.5 * (xs[:, :, None] == ys[:, None, :])).mean(axis=(1, 2))
    return float(np.percentile(p, 2.5)), float(np.percentile(p, 97.5))


def ordered(agents):
    return [a for a in ORDER if a in agents] + sorted(a for a in agents if a not in ORDER)


def fmt(v):
    m = 100 * np.mean(v)
    return f"{m:.1f} ± {100 * np.std(v, ddof=1):.1f}" if len(v) > 1 and np.std(v) > 0 else f"{m:.1f}"


rows = []
lines = ["# The navigator: test results", "",
         "Made by `sh assets/results/navigator/regenerate.sh` (THRONG_BIWI_DIR for ETH and Hotel), "
         "every agent under `assets/protocols/holonomic_1p75.toml` (1.75 m/s cap, a collision ends "
         "the episode). Safe success % (mean ± sample std over runs: a learned agent's five model "
         "seeds, an oracle's five layout seeds). Checkpoints were chosen on validation data only "
         "(select.sh, selection_*.csv). The unicycle rows run on that base under "
         "`platform_rules.toml` (the same rules without the cap).", ""]
seeds_file = os.path.join(out, "model_seeds.csv")
if os.path.exists(seeds_file):
    few = [l.strip().split(",") for l in open(seeds_file) if l.strip()]
    few = [(d, int(n)) for d, n in few if int(n) < 5]
    if few:
        lines += ["Rows with fewer than five model seeds so far run their one model on the five layout "
                  "seeds (their ± is layout spread, not seed spread): "
                  + ", ".join(f"`{d}` ({n})" for d, n in few) + ".", ""]
# validation: the chosen checkpoint of every run (select.sh), read before any test score
sel = sorted(glob.glob(os.path.join(out, "selection_*.csv")))
if sel:
    lines += ["## Validation of the chosen checkpoints (select.sh)", "",
              "| folder | seeds | synthetic (7 N) | recorded (3 windows) | score |", "|---|---|---|---|---|"]
    for f in sel:
        chosen = [r for r in csv.DictReader(open(f)) if r["chosen"] == "1"]
        if not chosen:
            continue
        col = lambda k: [float(r[k]) for r in chosen]
        span = lambda v: f"{min(v):.3f}" if len(v) == 1 else f"{np.mean(v):.3f} ({min(v):.3f}–{max(v):.3f})"
        name = os.path.basename(f)[len("selection_"):-len(".csv")]
        lines.append(f"| {name} | {', '.join(r['seed'] for r in chosen)} | {span(col('synthetic_safe_success'))} | "
                     f"{span(col('recorded_safe_success'))} | {span(col('validation_score'))} |")
    lines.append("")
# held-out scenes
for v in ("plain", "reactive"):
    tab = {s: merged((v, s)) for s in scenes}
    agents = ordered({a for t in tab.values() for a in t})
    lines += [f"## Held-out scenes, {v} replays", "", "| agent | " + " | ".join(scenes) + " |",
              "|---|" + "---|" * len(scenes)]
    for a in agents:
        cells = []
        for s in scenes:
            runs = [x for xs in tab[s].get(a, {}).values() for x in xs]
            cells.append(fmt(runs) if runs else "–")
            if runs:
                rows.append([f"heldout_{v}", s, a, len(runs), np.mean(runs), np.std(runs, ddof=1) if len(runs) > 1 else 0.0])
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    pairs = [(NAV, "PSS_Social")] + [(a, "ORCA") for a in agents if a not in ("ORCA", "MPC", "ORCA_unicycle", "PSS_Nav_unicycle")]
    if "PSS_Nav_unicycle" in agents:
        pairs.append(("PSS_Nav_unicycle", "ORCA_unicycle"))
    lines += ["", f"P(X > Y) on safe success per scene, {v} replays, with its 95 % bootstrap interval "
              "(above / below: the interval excludes 0.5):", "", "| X > Y | " + " | ".join(scenes) + " |",
              "|---|" + "---|" * len(scenes)]
    for mine, other in pairs:
        cells = []
        for s in scenes:
            x = [r for xs in tab[s].get(mine, {}).values() for r in xs]
            y = [r for xs in tab[s].get(other, {}).values() for r in xs]
            if x and y:
                lo, hi = interval(x, y)
                p = p_improve(x, y)
                verdict = "above" if lo > 0.5 else ("below" if hi < 0.5 else "unresolved")
                cells.append(f"{p:.2f} [{lo:.2f}, {hi:.2f}] {verdict}")
            else:
                cells.append("–")
        lines.append(f"| {mine} > {other} | " + " | ".join(cells) + " |")
    lines.append("")
# operating range
rng_tab = {}
for frame in ("ego", "paper", "unicycle"):
    for a, by in read(os.path.join(out, f"operating_range_{frame}", "random")).items():
        rng_tab.setdefault(a, {}).update(by)
    for n in (23, 27, 30):
        for a, by in read(os.path.join(out, f"operating_range_{frame}", f"file_{n}")).items():
            rng_tab.setdefault(a, {})[f"file {n}"] = [x for xs in by.values() for x in xs]
if rng_tab:
    cols = sorted({k for by in rng_tab.values() for k in by}, key=lambda k: (isinstance(k, str), k if isinstance(k, int) else int(k.split()[1])))
    lines += ["## Operating range: safe success % against N (the paper's random scenario; `file n`: the paper's arena as a file)", "",
              "| agent | " + " | ".join(str(c) for c in cols) + " |", "|---|" + "---|" * len(cols)]
    for a in ordered(rng_tab):
        lines.append(f"| {a} | " + " | ".join(fmt(rng_tab[a][c]) if c in rng_tab[a] else "–" for c in cols) + " |")
        for c in cols:
            if c in rng_tab[a]:
                rows.append(["operating_range", c, a, len(rng_tab[a][c]), np.mean(rng_tab[a][c]),
                             np.std(rng_tab[a][c], ddof=1) if len(rng_tab[a][c]) > 1 else 0.0])
    lines.append("")
    # the figure's points; examples/operating_range_figure.rs draws operating_range.{png,svg}
    with open(os.path.join(out, "operating_range_curve.csv.tmp"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["agent", "n", "safe_success_mean", "safe_success_std"])
        for a in ordered(rng_tab):
            for c in cols:
                if isinstance(c, int) and c in rng_tab[a]:
                    v = rng_tab[a][c]
                    sd = 100 * np.std(v, ddof=1) if len(v) > 1 else 0.0
                    w.writerow([a, c, f"{100 * np.mean(v):.2f}", f"{sd:.2f}"])
    os.replace(os.path.join(out, "operating_range_curve.csv.tmp"), os.path.join(out, "operating_range_curve.csv"))
with open(os.path.join(out, "results.csv.tmp"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["table", "scene_or_n", "agent", "runs", "safe_success_mean", "safe_success_std"])
    for r in rows:
        w.writerow(r[:4] + [f"{r[4]:.4f}", f"{r[5]:.4f}"])
os.replace(os.path.join(out, "results.csv.tmp"), os.path.join(out, "results.csv"))
with open(os.path.join(out, "summary.md.tmp"), "w") as f:
    f.write("\n".join(lines) + "\n")
os.replace(os.path.join(out, "summary.md.tmp"), os.path.join(out, "summary.md"))
print("\n".join(lines))
