"""Pools assets/results/real_crowds/<scene>/per_seed.csv into results.csv and summary.md.

Per scene and agent (the training seeds <Agent>_s<seed> pooled into <Agent>): the rates of
each (agent, training seed) averaged over the layout seeds, then the mean and sample std
(ddof = 1) over the training seeds. Usage: python3 summarise.py OUT SCENE...
"""
import csv, statistics, sys, re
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
    f.write("# Real crowds: safe success % (mean ± std over training seeds)\n\n")
    f.write("Made by `sh assets/results/real_crowds/regenerate.sh`; rows: agents, columns: UCY scenes.\n\n")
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
