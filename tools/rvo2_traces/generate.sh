#!/usr/bin/env bash
# Regenerates tests/data/rvo2-obstacle-traces.json from RVO2's C++ sources, the library
# Python-RVO2 wraps (the one docs/reference-mode.md §11.1's ORCA ran).
# Usage: bash tools/rvo2_traces/generate.sh PATH/TO/Python-RVO2
#   (git clone https://github.com/sybrenstuvel/Python-RVO2 && git -C Python-RVO2 checkout c2c46ba)
# No -march / -ffast-math: plain SSE2 f32 arithmetic, as the Python wheel builds it.
set -euo pipefail
src="${1:?usage: generate.sh PATH/TO/Python-RVO2}/src"
[ -f "$src/RVO.h" ] || { echo "error: no $src/RVO.h; pass a Python-RVO2 checkout" >&2; exit 2; }
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
g++ -O2 -std=c++11 -I"$src" "$here/trace.cpp" "$src"/{Agent,KdTree,Obstacle,RVOSimulator}.cpp -o "$tmp/trace"
out="$here/../../tests/data/rvo2-obstacle-traces.json"
"$tmp/trace" > "$tmp/out.json"
mv "$tmp/out.json" "$out"
echo "wrote $out"
