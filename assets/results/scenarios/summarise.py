"""One row per (scenario, agent) from each scenario's episodes.csv (and lidar/episodes.csv, the
lidar policy on the scenario's lidar variant, when present): the paper's rates beside the
obstacle metrics. Agents named `<name>_s<seed>` are training seeds of one policy: each keeps its
row, and a pooled row `<name>` follows (all their episodes, `models` = their count, and the
sample std over the models of success and safe success). Usage: summarise.py OUT_DIR SCENARIO..."""
import csv
import math
import os
import re
import statistics
import sys

out_dir, scenarios = sys.argv[1], sys.argv[2:]
rows = []
for s in scenarios:
    by_agent = {}
    for part in ("episodes.csv", os.path.join("lidar", "episodes.csv")):
        path = os.path.join(out_dir, s, part)
        if not os.path.exists(path):
            continue
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                by_agent.setdefault(r["agent"], []).append(r)
    pooled = {}
    for agent, eps in list(by_agent.items()):
        m = re.fullmatch(r"(.+)_s(\d+)", agent)
        if m:
            pooled.setdefault(m.group(1), []).append(agent)
    for name, members in pooled.items():
        by_agent[name] = [e for a in members for e in by_agent[a]]
    for agent, eps in by_agent.items():
        members = pooled.get(agent, [agent])
        rate = lambda a, pred: sum(pred(e) for e in by_agent[a]) / len(by_agent[a])
        spread = lambda pred: statistics.stdev(rate(a, pred) for a in members) if len(members) > 1 else ""
        n = len(eps)
        mean = lambda key: sum(float(e[key]) for e in eps) / n
        finite = [float(e["min_obstacle_clearance"]) for e in eps if math.isfinite(float(e["min_obstacle_clearance"]))]
        steps = sum(int(e["steps"]) for e in eps)
        rows.append({
            "scenario": s,
            "agent": agent,
            "pedestrians": eps[0]["density"],
            "models": len(members),
            "episodes": n,
            "success_rate": sum(e["outcome"] != "timeout" for e in eps) / n,
            "success_std_over_models": spread(lambda e: e["outcome"] != "timeout"),
            "safe_success_rate": sum(e["outcome"] == "safe_success" for e in eps) / n,
            "safe_success_std_over_models": spread(lambda e: e["outcome"] == "safe_success"),
            "ped_collisions_per_episode": mean("collisions"),
            "obstacle_collisions_per_episode": mean("obstacle_collisions"),
            "episodes_with_obstacle_contact": sum(int(e["obstacle_collisions"]) > 0 for e in eps) / n,
            "mean_min_obstacle_clearance": sum(finite) / len(finite) if finite else "",
            "avg_episode_length": steps / n,
            "freezing_rate": sum(int(e["freezing_steps"]) for e in eps) / max(steps, 1),
        })
path = os.path.join(out_dir, "results.csv")
with open(path + ".tmp", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.4f}" if isinstance(v, float) else v) for k, v in r.items()})
os.replace(path + ".tmp", path)
print(open(path).read())
