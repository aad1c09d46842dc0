#!/bin/sh
# The paper's sweep (random scenario, N = 11…21, 100 episodes per cell) among the fitted crowd with
# the paper's response to the robot kept (assets/crowds/ucy_sfm_paper_robot.toml: the fitted
# pedestrian–pedestrian SFM, the robot's term at the paper's A = 3, B = 0.4): ORCA and SFM on the
# five layout seeds, the shipped PSS_Social and PSS_Social_ucy each model on its own layout seed;
# into robot_response.csv (per_seed rows) and robot_response.md (mean ± sd, beside the fitted
# crowd's calibrated_sweep.csv / oracles_calibrated_sweep.csv). About 1 min on 2 cores.
#   sh assets/results/calibrated_crowd/robot_response.sh      (THRONG selects the binary)
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/calibrated_crowd
CROWD=assets/crowds/ucy_sfm_paper_robot.toml
$THRONG eval --force --policy orca --name ORCA --policy sfm --name SFM --crowd "$CROWD" \
  --out results/calibrated_crowd/robot_oracles >/dev/null
cp results/calibrated_crowd/robot_oracles/per_seed.csv "$OUT/robot_response.csv"
for a in pss_social:PSS_Social pss_social_ucy:PSS_Social_ucy; do
  for m in 9 10 42 123 456; do
    $THRONG eval --force --policy "assets/policies/${a%%:*}/seed_$m" --name "${a#*:}_s$m" --seeds "$m" \
      --crowd "$CROWD" --out "results/calibrated_crowd/robot/${a%%:*}_$m" >/dev/null
    tail -n +2 "results/calibrated_crowd/robot/${a%%:*}_$m/per_seed.csv" >> "$OUT/robot_response.csv"
  done
done
python3 - "$OUT" <<'PY'
import csv, re, statistics, sys
from collections import defaultdict
out = sys.argv[1]
def table(path, oracles=None):
    rows = list(csv.DictReader(open(path)))
    if oracles:
        rows += list(csv.DictReader(open(oracles)))
    by = defaultdict(lambda: defaultdict(list))  # agent -> run (model seed, or layout seed) -> rows
    for r in rows:
        a = re.sub(r"_s\d+$", "", r["agent"])
        by[a][r["agent"] if a != r["agent"] else r["seed"]].append(r)
    return by
def cell(by, a, key, scale):
    vals = [scale * statistics.mean(float(r[key]) for r in rs) for rs in by[a].values()]
    return f"{statistics.mean(vals):.1f} ± {statistics.stdev(vals):.1f}" if scale == 100 else f"{statistics.mean(vals):.2f} ± {statistics.stdev(vals):.2f}"
fitted = table(f"{out}/calibrated_sweep.csv", f"{out}/oracles_calibrated_sweep.csv")
kept = table(f"{out}/robot_response.csv")
with open(f"{out}/robot_response.md", "w") as f:
    f.write("# The fitted crowd with the paper's response to the robot kept\n\n")
    f.write("Made by `sh assets/results/calibrated_crowd/robot_response.sh`. The paper's sweep (N = 11–21, 100 episodes per cell); "
            "learned agents: mean ± sd over the 5 training seeds (each on its own layout seed), ORCA and SFM over the 5 layout seeds. "
            "Fitted crowd: `ucy_sfm.toml` (the robot repels as a fitted pedestrian does, B = 0.063); kept: `ucy_sfm_paper_robot.toml` "
            "(the same crowd, the robot's term at the paper's A = 3, B = 0.4).\n\n")
    f.write("| agent | safe success %, fitted crowd | safe success %, paper's robot response | collisions / episode, fitted | collisions / episode, kept |\n|---|---|---|---|---|\n")
    for a in ["PSS_Social", "PSS_Social_ucy", "ORCA", "SFM"]:
        f.write(f"| {a} | {cell(fitted, a, 'safe_success_rate', 100)} | {cell(kept, a, 'safe_success_rate', 100)} | "
                f"{cell(fitted, a, 'collision_per_episode', 1)} | {cell(kept, a, 'collision_per_episode', 1)} |\n")
print(open(f"{out}/robot_response.md").read())
PY
