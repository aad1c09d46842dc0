"""How close real people come to each other, against the paper's collision distance: for each
UCY recording (assets/recorded_crowds/ucy/, metres), the share of pedestrian-rows whose nearest
other pedestrian in the same row is closer than d, for d = 0.3, 0.45 and 0.6 m, and the median
nearest-neighbour distance. The paper's collision test is a centre distance below 0.30 scene
units, which the recorded-crowd scale (0.5 units per metre, docs/scenario-files.md) makes 0.6 m.
Writes contact_distance.csv beside this script.
Usage: python3 assets/results/calibrated_crowd/contact_distance.py
"""
import csv
import math
import statistics
from collections import defaultdict
from pathlib import Path

HERE = Path(__file__).parent
DATA = HERE.parents[2] / "assets" / "recorded_crowds" / "ucy"
SCENES = ["crowds_zara01", "crowds_zara02", "crowds_zara03", "students001", "students003",
          "uni_examples"]
DISTANCES = [0.3, 0.45, 0.6]


def main():
    out = []
    for scene in SCENES:
        rows = defaultdict(list)
        for line in (DATA / f"{scene}.txt").read_text().split("\n"):
            f = line.split()
            if len(f) == 4:
                rows[float(f[0])].append((float(f[2]), float(f[3])))
        nearest = []
        for people in rows.values():
            for i, (x, y) in enumerate(people):
                d = min((math.hypot(x - u, y - v) for j, (u, v) in enumerate(people) if j != i),
                        default=None)
                if d is not None:
                    nearest.append(d)
        row = {"scene": scene.replace("crowds_", ""), "pedestrian_rows": len(nearest),
               "median_nearest_m": f"{statistics.median(nearest):.3f}"}
        for d in DISTANCES:
            row[f"share_within_{d}m"] = f"{sum(n < d for n in nearest) / len(nearest):.4f}"
        out.append(row)
    with open(HERE / "contact_distance.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(out[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(out)


if __name__ == "__main__":
    main()
