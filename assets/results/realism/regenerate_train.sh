#!/bin/sh
# Regenerates the second pass of docs/realism.md §4–§5: every fit sees only the three training
# recordings (students001, crowds_zara03, uni_examples); the five test scenes (biwi_eth,
# biwi_hotel, crowds_zara01, crowds_zara02, students003) are only scored.
#   1. leave-one-out over the training recordings and one fit on all three, per model and
#      objective: calibrate_train_<set>/ (fits.csv with the parameters per fold and those on a
#      bound of the search box, heldout.csv, summary.md, one toml per fold and train_<set>.toml,
#      copied to assets/crowds/);
#   2. every model scored on the five test scenes: heldout_test/<set>/ (realism.csv,
#      fundamental_diagram.csv, summary.md, fd_<set>_<scene>.png) and the ablations
#      heldout_test/<set>/ablation.csv (each fitted parameter back to its default in turn);
#   3. heldout_test/REPORT.md, the tables (heldout_table.py).
#   THRONG_BIWI_DIR=/path/to/biwi sh assets/results/realism/regenerate_train.sh  (repository root)
# SKIP_FIT=1 keeps the calibrate_train_* folders already there. THRONG selects the binary
# (default: cargo run --release). GENERATIONS, POPULATION, STRIDE: the CMA-ES budget (20, 10, 10).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/realism
: "${THRONG_BIWI_DIR:?set THRONG_BIWI_DIR to the folder holding biwi_eth.txt and biwi_hotel.txt}"
export THRONG_BIWI_DIR
G=${GENERATIONS:-20}
P=${POPULATION:-10}
S=${STRIDE:-10}
# set name, model, objective
FITS="sfm_ade_collision:sfm:ade_collision sfm:sfm:interaction orca:orca:interaction ttc:ttc:interaction"
for f in $FITS; do
  set_name=${f%%:*}; rest=${f#*:}; model=${rest%%:*}; objective=${rest#*:}
  if [ -z "${SKIP_FIT:-}" ]; then
    $THRONG calibrate --model "$model" --objective "$objective" --scenes train --ship-on train \
      --ship-name "train_$set_name" --seed 1 --generations "$G" --population "$P" --stride "$S" \
      --out "$OUT/calibrate_train_$set_name" >/dev/null
  fi
  cp "$OUT/calibrate_train_$set_name/train_$set_name.toml" assets/crowds/
done
[ -n "${FITS_ONLY:-}" ] && exit 0
H=$OUT/heldout_test
mkdir -p "$H"
$THRONG realism --model cv --scenes test --out "$H/cv" >/dev/null
for m in sfm orca ttc; do
  $THRONG realism --model $m --scenes test --plot --out "$H/$m" >/dev/null
done
for f in $FITS; do
  set_name=${f%%:*}; rest=${f#*:}; model=${rest%%:*}
  $THRONG realism --model "$model" --params "assets/crowds/train_$set_name.toml" --scenes test \
    --plot --ablate --out "$H/train_$set_name" >/dev/null
done
# the fundamental diagrams are kept as PNG; the distribution plots are regenerated on demand
rm -f "$H"/*/*.svg "$H"/*/speed_*.png "$H"/*/nearest_*.png
python3 "$OUT/heldout_table.py" "$OUT" > "$H/REPORT.md"
