#!/bin/sh
# Picks the lidar PSS_Social checkpoint to ship from a training run and copies it to
# assets/policies/pss_social_lidar/. The rule is the one every shipped agent follows, fixed
# before any test cell is read: of RUN/best and RUN/final, the one with the higher mean safe
# success on validation layouts (seeds 1-5, disjoint from the reported 9,10,42,123,456),
# averaged over the four lidar scenario files; ties go to best/.
#   sh assets/results/scenarios/select_lidar.sh RUN     (RUN: a `throng train` output folder of
#   assets/configs/pss_social_lidar.toml, e.g. runs/pss_social_lidar/seed_42)
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
RUN=${1:?usage: select_lidar.sh RUN}
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/scenarios
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for c in best final; do
  for s in doorway corridor_pillars crossing_flows bottleneck_40; do
    $THRONG eval --policy "$RUN/$c" --name "lidar_$c" --scenario "assets/scenarios/lidar/$s.toml" \
      --seeds 1,2,3,4,5 --episodes 100 --out "$TMP/$c/$s" > /dev/null
  done
done
python3 - "$TMP" "$OUT/lidar_selection.csv" <<'PY'
import csv, sys
tmp, out = sys.argv[1], sys.argv[2]
score = {}
for c in ("best", "final"):
    v = []
    for s in ("doorway", "corridor_pillars", "crossing_flows", "bottleneck_40"):
        v += [float(r["safe_success_rate"]) for r in csv.DictReader(open(f"{tmp}/{c}/{s}/per_seed.csv"))]
    score[c] = sum(v) / len(v)
pick = "best" if score["best"] >= score["final"] else "final"
with open(out + ".tmp", "w", newline="") as f:
    f.write("val_best,val_final,chosen\n")
    f.write(f"{score['best']:.4f},{score['final']:.4f},{pick}\n")
import os; os.replace(out + ".tmp", out)
print(pick)
PY
pick=$(tail -n 1 "$OUT/lidar_selection.csv" | cut -d, -f3)
dest=assets/policies/pss_social_lidar
rm -rf "$dest"; mkdir -p "$dest"
cp "$RUN/$pick"/checkpoint.toml "$RUN/$pick"/model.bpk "$RUN/$pick"/normalizer.toml "$dest/"
cp "$RUN/metrics.csv" "$OUT/lidar_training.csv"
echo "shipped $RUN/$pick as $dest"
