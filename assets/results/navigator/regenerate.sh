#!/bin/sh
# Regenerates assets/results/navigator/ (docs/navigator.md): the navigator's test evaluation, read
# only after its checkpoints were chosen on validation data (select.sh).
# 1. operating_range_{ego,paper}/: the paper's random scenario at N = 0 ... 23 and the paper's arena
#    as a file with 23, 27, 30 pedestrians (assets/scenarios/operating_range/), layout seeds
#    9, 10, 42, 123, 456 x EPISODES_RANGE (default 100), under assets/protocols/holonomic_1p75.toml:
#    the navigator and its ablation rows (ego frame) in one run, ORCA, MPC and the shipped
#    PSS_Social (paper frame) in another (a run observes in one frame).
# 2. heldout_{ego,paper}/<scene>/: the five test scenes, plain and reactive (zara01, zara02,
#    students003 from assets/scenarios/real_crowds/; ETH and Hotel written here from the user's
#    copy in THRONG_BIWI_DIR, skipped with a message without it), layout seeds as above x
#    EPISODES (default 20), the same protocol.
# 3. summarise.py: results.csv, summary.md (safe success per agent and scene, P(navigator > ORCA)
#    with a 95 % bootstrap interval) and operating_range_curve.csv, drawn as operating_range.{png,svg}
#    (examples/operating_range_figure.rs).
#   THRONG_BIWI_DIR=DIR sh assets/results/navigator/regenerate.sh     (from the repository root)
# FRAMES=paper (or ego) runs one frame's agents only. THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
EPISODES=${EPISODES:-20}
EPISODES_RANGE=${EPISODES_RANGE:-100}
OUT=assets/results/navigator
P=assets/protocols/holonomic_1p75.toml
SEEDS=9,10,42,123,456
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# the learned agents of each frame: shipped folders of five seeds
set_ego() {
  set --
  # a folder of five seeds runs each model on its own layout seed; a row with fewer seeds so far
  # runs its one model (its first seed) on all five layout seeds
  for a in pss_nav:PSS_Nav pss_nav_crowds:PSS_Nav_crowds pss_nav_range:PSS_Nav_range pss_nav_ego:PSS_Nav_ego pss_social_ego:PSS_Social_ego; do
    d=assets/policies/${a%%:*}
    [ -d "$d" ] || continue
    n=$(ls -d "$d"/seed_* 2>/dev/null | wc -l)
    if [ "$n" -ge 5 ]; then set -- "$@" --policy "$d" --name "${a#*:}"
    elif [ "$n" -ge 1 ]; then set -- "$@" --policy "$(ls -d "$d"/seed_* | head -1)" --name "${a#*:}"; fi
  done
  EGO="$*"
}
set_ego
PAPER="--policy orca --name ORCA --policy mpc --name MPC --policy assets/policies/pss_social --name PSS_Social"
run() { # frame out args...
  frame=$1; out=$2; shift 2
  if [ "$frame" = ego ]; then agents=$EGO; else agents=$PAPER; fi
  # shellcheck disable=SC2086
  $THRONG eval --force $agents --protocol "$P" --seeds "$SEEDS" --out "$out" "$@" >/dev/null
  rm -f "$out"/episodes.csv "$out"/*.svg
}
for frame in ${FRAMES:-ego paper}; do
  run $frame "$OUT/operating_range_$frame/random" --densities 0,1,2,3,4,6,8,11,13,15,17,19,21,23 --episodes "$EPISODES_RANGE"
  for n in 23 27 30; do
    run $frame "$OUT/operating_range_$frame/file_$n" --scenario "assets/scenarios/operating_range/paper_arena_$n.toml" --episodes "$EPISODES_RANGE"
  done
done
# ETH and Hotel: scenario files like the shipped UCY ones, on the user's copy
SCENES="zara01 zara02 students003"
if [ -n "${THRONG_BIWI_DIR:-}" ]; then
  for s in eth:biwi_eth:5.8:4.4 hotel:biwi_hotel:2.2:4.0; do
    IFS=: read -r name file hx hy <<EOT
$s
EOT
    for v in plain reactive; do
      mkdir -p "$tmp/$v"
      {
        echo "schema = \"throng.scenario/1\""
        if [ $v = plain ]; then echo "name = \"$name\""; else echo "name = \"${name}_reactive\""; fi
        echo "max_steps = 120"
        echo "[arena]"
        echo "min = [-$hx, -$hy]"
        echo "max = [$hx, $hy]"
        echo "[robot]"
        echo "[crowd.replay]"
        echo "file = \"$THRONG_BIWI_DIR/$file.txt\""
        echo "scale = 0.5"
        echo "distance = [1.8, 2.6]"
        if [ $v = reactive ]; then echo "reactive = { model = \"sfm\", radius = 1.0 }"; fi
      } > "$tmp/$v/$name.toml"
    done
  done
  SCENES="eth hotel $SCENES"
else
  echo "ETH and Hotel skipped: THRONG_BIWI_DIR is not set (assets/recorded_crowds/README.md says where to get them)" >&2
fi
for s in $SCENES; do
  for v in plain reactive; do
    case $s in
      eth|hotel) f=$tmp/$v/$s.toml ;;
      *) if [ $v = plain ]; then f=assets/scenarios/real_crowds/$s.toml; else f=assets/scenarios/real_crowds/reactive/$s.toml; fi ;;
    esac
    for frame in ${FRAMES:-ego paper}; do
      run $frame "$OUT/heldout_$frame/$v/$s" --scenario "$f" --episodes "$EPISODES"
      rm -f "$OUT/heldout_$frame/$v/$s"/*.png
    done
  done
done
# the unicycle navigator on its base, beside ORCA on the same base, under platform_rules (the
# holonomic cap does not apply to a base that bounds its own speed)
U=assets/policies/pss_nav_unicycle
if [ -d "$U" ] && [ "${FRAMES:-ego paper}" != paper ]; then
  n=$(ls -d "$U"/seed_* | wc -l)
  if [ "$n" -ge 5 ]; then up=$U; else up=$(ls -d "$U"/seed_* | head -1); fi
  uni() { # out args...
    out=$1; shift
    $THRONG eval --force --policy "$up" --name PSS_Nav_unicycle --policy orca --name ORCA_unicycle \
      --kinematics unicycle --protocol assets/protocols/platform_rules.toml --seeds "$SEEDS" --out "$out" "$@" >/dev/null
    rm -f "$out"/episodes.csv "$out"/*.svg
  }
  uni "$OUT/operating_range_unicycle/random" --densities 0,1,2,3,4,6,8,11,13,15,17,19,21,23 --episodes "$EPISODES_RANGE"
  for s in $SCENES; do
    for v in plain reactive; do
      case $s in
        eth|hotel) f=$tmp/$v/$s.toml ;;
        *) if [ $v = plain ]; then f=assets/scenarios/real_crowds/$s.toml; else f=assets/scenarios/real_crowds/reactive/$s.toml; fi ;;
      esac
      uni "$OUT/heldout_unicycle/$v/$s" --scenario "$f" --episodes "$EPISODES"
      rm -f "$OUT/heldout_unicycle/$v/$s"/*.png
    done
  done
fi
# how many model seeds each learned agent has (a row with fewer than five ran its one model)
for d in assets/policies/pss_nav assets/policies/pss_nav_* assets/policies/pss_social_ego; do
  [ -d "$d" ] && echo "$(basename "$d"),$(ls -d "$d"/seed_* 2>/dev/null | wc -l)"
done > "$OUT/model_seeds.csv"
python3 "$OUT/summarise.py" "$OUT" $SCENES
${FIGURE:-cargo run --release --quiet --example operating_range_figure --} "$OUT"
