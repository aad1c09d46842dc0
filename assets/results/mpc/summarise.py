"""summary.md of assets/results/mpc/: safe success, collisions per episode and freezing per
policy, mean ± sample std over the layout seeds, on the paper's sweep (all densities pooled per
seed) and per UCY replay scene, plain and reactive (per_seed.csv of each run)."""
import csv, statistics, sys
from collections import defaultdict

out = sys.argv[1]
POLICIES = ["MPC", "ORCA", "SFM"]
SCENES = ["zara01", "zara02", "zara03", "students001", "students003", "uni_examples"]

def per_seed(path):
    by = defaultdict(lambda: defaultdict(list))  # agent -> seed -> rows
    for r in csv.DictReader(open(path)):
        by[r["agent"]][r["seed"]].append(r)
    return by

def cell(by, agent, key, scale):
    vals = [scale * statistics.mean(float(r[key]) for r in rows) for rows in by[agent].values()]
    if not vals:
        return "–"
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    return f"{statistics.mean(vals):.1f} ± {sd:.1f}" if scale == 100 else f"{statistics.mean(vals):.2f} ± {sd:.2f}"

with open(f"{out}/summary.md", "w") as f:
    f.write("# The sampling-MPC robot beside ORCA and SFM\n\n")
    f.write("Made by `sh assets/results/mpc/regenerate.sh`. Cells: mean ± sample std over the layout "
            "seeds 9, 10, 42, 123, 456 (the paper's sweep: each seed's rate over its six densities).\n")
    for title, key, scale in [("Safe success %", "safe_success_rate", 100),
                              ("Collisions per episode", "collision_per_episode", 1),
                              ("Freezing % of steps", "freezing_rate", 100)]:
        f.write(f"\n## {title}\n\n| policy | paper's sweep | " + " | ".join(SCENES) + " | "
                + " | ".join(f"{s} reactive" for s in SCENES) + " |\n|---|" + "---|" * (1 + 2 * len(SCENES)) + "\n")
        sweep = per_seed(f"{out}/paper_sweep/per_seed.csv")
        plain = {s: per_seed(f"{out}/plain/{s}/per_seed.csv") for s in SCENES}
        reactive = {s: per_seed(f"{out}/reactive/{s}/per_seed.csv") for s in SCENES}
        for a in POLICIES:
            cells = [cell(sweep, a, key, scale)] + [cell(plain[s], a, key, scale) for s in SCENES] \
                + [cell(reactive[s], a, key, scale) for s in SCENES]
            f.write(f"| {a} | " + " | ".join(cells) + " |\n")
print(f"wrote {out}/summary.md")
