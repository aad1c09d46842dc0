#!/bin/sh
# Training throughput with the training-scene replays in the mix (navigator.toml, A) against the
# same recipe without them (navigator_crowds.toml, B: synthetic only), A/B in turn on one machine
# in one run (docs/navigator.md "Speed"); two updates of the paper's 64 envs x 2048 steps each.
# Usage: THRONG=<throng binary> sh assets/results/bench/navigator_train.sh > assets/results/bench/navigator_train.txt
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:?set THRONG to a release throng binary}
tmp=$(mktemp -d)
echo "# bench: the navigator's training throughput, replays in the mix (A) vs synthetic only (B), $(date -u +%F)"
echo "# $(grep -m1 'model name' /proc/cpuinfo)"
farm-bench -n 5 --timeout 900 \
  --vs "sh -c 'exec $THRONG bench train --json --config assets/configs/navigator_crowds.toml --updates 2 >>$tmp/b.json 2>&1'" \
  -- sh -c "exec $THRONG bench train --json --config assets/configs/navigator.toml --updates 2 >>$tmp/a.json 2>&1"
for x in a b; do
  printf '# %s env_steps_per_s (bench train'"'"'s own figure, warm-up first): ' "$x"
  python3 -c "import json,sys; print(' '.join(str(round(json.loads(l)['env_steps_per_s'])) for l in open(sys.argv[1]) if l.startswith('{')))" "$tmp/$x.json"
done
rm -rf "$tmp"
