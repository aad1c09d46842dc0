"""Pools assets/results/real_crowds/<scene>/per_seed.csv into results.csv and summary.md.

Per scene and agent (the training seeds <Agent>_s<seed> pooled into <Agent>): the rates of
each (agent, training seed) averaged over the layout seeds, then the mean and sample std
(ddof = 1) over the training seeds. Usage: python3 summarise.py OUT SCENE...
"""
import csv, os, statistics, sys, re
from collections import defaultdict

out, scenes = sys.argv[1], sys.argv[2:]
cols = ["success_rate", "safe_success_rate", "collision_per_episode", "freezing_rate", "avg_episode_length"]
rows = []
for s in scenes:
    per_model = defaultdict(lambda: defaultdict(list))
    n = None
    for r in csv.DictReader(open(f"{out}/{s}/per_seed.csv")):
        n = r["density"]
        for c in cols:
            per_model[r["agent"]][c].append(float(r[c]))
    pooled = defaultdict(lambda: defaultdict(list))
    for agent, v in per_model.items():
        name = re.sub(r"_s\d+$", "", agent)
        for c in cols:
            pooled[name][c].append(statistics.mean(v[c]))
    for name, v in pooled.items():
        row = {"scene": s, "agent": name, "slots": n, "models": len(v[cols[0]])}
        for c in cols:
            row[c] = statistics.mean(v[c])
            row[c + "_std"] = statistics.stdev(v[c]) if len(v[c]) > 1 else 0.0
        rows.append(row)
fields = ["scene", "agent", "slots", "models"] + [x for c in cols for x in (c, c + "_std")]
with open(f"{out}/results.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in r.items()})
agents = list(dict.fromkeys(r["agent"] for r in rows))
with open(f"{out}/summary.md", "w") as f:
    variant = os.path.basename(os.path.normpath(out))
    if variant == "real_crowds":
        f.write("# Real crowds: safe success % (mean ± std over training seeds)\n\n")
        f.write("Made by `sh assets/results/real_crowds/regenerate.sh`; rows: agents, columns: UCY scenes.\n\n")
    else:
        f.write(f"# Real crowds, {variant}: safe success % (mean ± std over training seeds)\n\n")
        f.write(f"Made by `VARIANT={variant} sh assets/results/real_crowds/regenerate.sh`; rows: agents, columns: UCY scenes.\n\n")
    f.write("| agent | " + " | ".join(scenes) + " |\n|---|" + "---|" * len(scenes) + "\n")
    for a in agents:
        cells = []
        for s in scenes:
            r = next((r for r in rows if r["scene"] == s and r["agent"] == a), None)
            cells.append("–" if r is None else (f"{100*r['safe_success_rate']:.1f}" + (f" ± {100*r['safe_success_rate_std']:.1f}" if r["models"] > 1 else "")))
        f.write(f"| {a} | " + " | ".join(cells) + " |\n")
    for title, c, scale, fmt in [("Success %", "success_rate", 100, ".1f"), ("Collisions per episode", "collision_per_episode", 1, ".2f"), ("Freezing % of steps", "freezing_rate", 100, ".1f")]:
        f.write(f"\n## {title}\n\n| agent | " + " | ".join(scenes) + " |\n|---|" + "---|" * len(scenes) + "\n")
        for a in agents:
            cells = []
            for s in scenes:
                r = next((r for r in rows if r["scene"] == s and r["agent"] == a), None)
                cells.append("–" if r is None else format(scale * r[c], fmt))
            f.write(f"| {a} | " + " | ".join(cells) + " |\n")

# Safe success by density bin, twice: by the task's density (episodes.csv's task_density: the
# recorded crowd in the corridor of half-width 1 around the straight start–goal segment over the
# episode's window, per m², scene units; the same for every agent: src/eval/task_density.rs),
# and by the robot-path density (local_density: the mean, over the episode's steps, of the active
# pedestrians within 1 m of the robot per m²; it depends on where the agent went). All scenes and
# layout seeds pooled; per (agent, training seed) the share of its episodes in the bin that are
# safe successes, then the mean and sample std over the training seeds (models with no episode in
# the bin are left out of that bin).
EDGES = [0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 2.5]
def bin_of(x):
    return max(i for i, e in enumerate(EDGES) if x >= e)
def label(i):
    return f"{EDGES[i]:g}–{EDGES[i+1]:g}" if i + 1 < len(EDGES) else f"≥{EDGES[i]:g}"
def binned(column, csv_name, title):
    per = defaultdict(lambda: [0, 0])  # (agent, model, bin) -> [safe, episodes]
    for s in scenes:
        for r in csv.DictReader(open(f"{out}/{s}/episodes.csv")):
            k = (re.sub(r"_s\d+$", "", r["agent"]), r["agent"], bin_of(float(r[column])))
            per[k][0] += r["outcome"] == "safe_success"
            per[k][1] += 1
    bins_rows = []
    for a in agents:
        for b in range(len(EDGES)):
            cells = [(v[0] / v[1], v[1]) for (ag, _, bb), v in per.items() if ag == a and bb == b]
            if not cells:
                continue
            rates = [c[0] for c in cells]
            bins_rows.append({"agent": a, "bin": label(b), "lo": EDGES[b], "models": len(cells),
                              "episodes": sum(c[1] for c in cells),
                              "safe_success_rate": statistics.mean(rates),
                              "safe_success_rate_std": statistics.stdev(rates) if len(rates) > 1 else 0.0})
    with open(f"{out}/{csv_name}", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(bins_rows[0]), lineterminator="\n")
        w.writeheader()
        for r in bins_rows:
            w.writerow({k: (f"{v:.4f}" if isinstance(v, float) and k.startswith("safe") else v) for k, v in r.items()})
    with open(f"{out}/summary.md", "a") as f:
        f.write(f"\n## Safe success % by {title}\n\n")
        f.write("Cells: mean ± std over training seeds (episodes in the bin, all models together).\n\n")
        f.write("| agent | " + " | ".join(label(b) for b in range(len(EDGES))) + " |\n|---|" + "---|" * len(EDGES) + "\n")
        for a in agents:
            cells = []
            for b in range(len(EDGES)):
                r = next((r for r in bins_rows if r["agent"] == a and r["bin"] == label(b)), None)
                cells.append("–" if r is None else f"{100*r['safe_success_rate']:.1f}" + (f" ± {100*r['safe_success_rate_std']:.1f}" if r["models"] > 1 else "") + f" ({r['episodes']})")
            f.write(f"| {a} | " + " | ".join(cells) + " |\n")
binned("task_density", "density_bins.csv",
       "the task's density (the recorded crowd within 1 of the straight start–goal segment over the episode's window, per m², scene units; the same for every agent; all scenes)")
binned("local_density", "density_bins_robot_path.csv",
       "robot-path density (pedestrians within 1 m of the robot per m², scene units; depends on where the agent went; all scenes)")
