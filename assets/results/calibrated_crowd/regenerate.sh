#!/bin/sh
# Regenerates assets/results/calibrated_crowd/: does training among the calibrated crowd
# (assets/crowds/ucy_sfm.toml, docs/realism.md) matter for the robot? The shipped PSS_Social
# (trained among the paper's SFM crowd) and PSS_Social_ucy (trained among the calibrated one,
# assets/policies/pss_social_ucy/), 5 training seeds each, the checkpoint of each run chosen by
# the validation rule (assets/results/<agent>/selection.csv), evaluated on
#   (a) the paper's sweep: each seed's model on its own layout seed, N = 11..21, 100 episodes
#       (the test rows regenerate.sh already wrote: assets/results/<agent>/test_seed<S>_<pick>.csv);
#   (a') the same sweep among the calibrated crowd (`eval --crowd`);
#   (b) the six UCY replay scenes (assets/scenarios/real_crowds/, non-reactive) and (b') their
#       reactive twins (real_crowds/reactive/), layout seeds 9,10,42,123,456 x EPISODES (20).
# ORCA and SFM run beside them on every setting (layout seeds 9,10,42,123,456), for scale, and
# contact_distance.py measures how close the recorded people come to each other.
# Then summarise.py writes summary.md (mean ± sd over the 5 training seeds; ORCA, SFM: over the
# 5 layout seeds).
#   sh assets/results/calibrated_crowd/regenerate.sh      (from anywhere; THRONG selects the binary)
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
EPISODES=${EPISODES:-20}
OUT=assets/results/calibrated_crowd
SCENES="zara01 zara02 zara03 students001 students003 uni_examples"
for a in pss_social pss_social_ucy; do
  [ -f "assets/results/$a/selection.csv" ] || { echo "error: no assets/results/$a/selection.csv; run bash assets/results/regenerate.sh $a first" >&2; exit 2; }
done
policies() {
  set -- --policy orca --name ORCA --policy sfm --name SFM
  for a in pss_social:PSS_Social pss_social_ucy:PSS_Social_ucy; do
    for m in 9 10 42 123 456; do
      set -- "$@" --policy "assets/policies/${a%%:*}/seed_$m" --name "${a#*:}_s$m"
    done
  done
  echo "$@"
}
# ORCA and SFM on the paper's sweep, among the paper's and the calibrated crowd
$THRONG eval --force --policy orca --name ORCA --policy sfm --name SFM \
  --out results/calibrated_crowd/oracles_paper >/dev/null
cp results/calibrated_crowd/oracles_paper/per_seed.csv "$OUT/oracles_paper_sweep.csv"
$THRONG eval --force --policy orca --name ORCA --policy sfm --name SFM --crowd assets/crowds/ucy_sfm.toml \
  --out results/calibrated_crowd/oracles_calibrated >/dev/null
cp results/calibrated_crowd/oracles_calibrated/per_seed.csv "$OUT/oracles_calibrated_sweep.csv"
# (a') the paper's sweep among the calibrated crowd, each model on its own layout seed
rm -f "$OUT/calibrated_sweep.csv"
for a in pss_social:PSS_Social pss_social_ucy:PSS_Social_ucy; do
  for m in 9 10 42 123 456; do
    $THRONG eval --force --policy "assets/policies/${a%%:*}/seed_$m" --name "${a#*:}_s$m" --seeds "$m" \
      --crowd assets/crowds/ucy_sfm.toml --out "results/calibrated_crowd/sweep/${a%%:*}_$m" >/dev/null
    f="results/calibrated_crowd/sweep/${a%%:*}_$m/per_seed.csv"
    if [ -f "$OUT/calibrated_sweep.csv" ]; then tail -n +2 "$f" >> "$OUT/calibrated_sweep.csv"
    else cp "$f" "$OUT/calibrated_sweep.csv"; fi
  done
done
# (b), (b') the replays
for v in plain reactive; do
  rm -f "$OUT/replay_$v.csv"
  dir=assets/scenarios/real_crowds; [ "$v" = reactive ] && dir=$dir/reactive
  for s in $SCENES; do
    # shellcheck disable=SC2046
    $THRONG eval --force $(policies) --scenario "$dir/$s.toml" --seeds 9,10,42,123,456 \
      --episodes "$EPISODES" --out "results/calibrated_crowd/$v/$s" >/dev/null
    f="results/calibrated_crowd/$v/$s/per_seed.csv"
    if [ -f "$OUT/replay_$v.csv" ]; then tail -n +2 "$f" >> "$OUT/replay_$v.csv"
    else cp "$f" "$OUT/replay_$v.csv"; fi
  done
done
python3 "$OUT/contact_distance.py"
python3 "$OUT/summarise.py" "$OUT"
