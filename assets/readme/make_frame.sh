#!/usr/bin/env bash
# Regenerates assets/readme/recording_frame.png, the front page's picture: the last frame of a
# Rerun recording of one evaluation episode, as the real Rerun viewer draws it.
#
#   bash assets/readme/make_frame.sh            # from the repository root
#
# Needs: a release build of throng (THRONG, default target/release/throng: `cargo build
# --release`), the viewer pinned to the SDK's version (`python3 -m pip install
# rerun-sdk==0.36.3`), a Vulkan driver (without a GPU Mesa's lavapipe: `apt-get install
# mesa-vulkan-drivers`) and ImageMagick (`apt-get install imagemagick`). No display: the viewer
# runs headless (`rerun --headless`) and saves its own screenshot when asked over gRPC.
set -euo pipefail
cd "$(dirname "$0")/../.."

THRONG="${THRONG:-target/release/throng}"
OUT="${OUT:-assets/readme/recording_frame.png}"
RRD="recordings/orca_n21_s42_e7.rrd"
# The recording's blueprint plays the `step` timeline at 10 steps/s: 98 steps are over in about
# 10 s, and the viewer stops on the last frame, the one captured.
WAIT_S="${WAIT_S:-25}"
PORT="${PORT:-9899}"

# The episode: ORCA, N = 21, layout seed 42, episode 7 of the paper's sweep (a safe success in
# 98 steps). The README's command, `cargo run --release -- record ...`, writes the same file.
"$THRONG" record --policy orca --density 21 --seed 42 --episode 7

# The viewer binary itself (`python3 -m rerun` would run it as a child, which a kill misses).
rerun_bin="$(python3 - <<'PY'
import os

import rerun
import rerun_cli

if rerun.__version__ != "0.36.3":
    raise SystemExit(f"rerun-sdk {rerun.__version__}; the recording's SDK is 0.36.3")
print(os.path.join(os.path.dirname(rerun_cli.__file__), "rerun"))
PY
)"
# A viewer already listening there would be handed the file instead, beside what it holds.
if python3 -c "import socket, sys; socket.create_connection(('127.0.0.1', int(sys.argv[1])), 1)" \
  "$PORT" 2>/dev/null; then
  echo "port $PORT is taken (a running viewer?): set PORT" >&2
  exit 1
fi

work="$(mktemp -d)"
viewer_pid=""
cleanup() {
  if [[ -n "$viewer_pid" ]]; then kill "$viewer_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

# A fresh viewer state (no panel layout remembered from an earlier session), 1600 × 1000 logical
# points at 1 pixel per point when headless; RUST_LOG=error keeps the viewer's log lines out of
# its notification panel.
mkdir -m 700 "$work/run"
XDG_DATA_HOME="$work/data" XDG_CONFIG_HOME="$work/config" XDG_CACHE_HOME="$work/cache" \
  XDG_RUNTIME_DIR="$work/run" RUST_LOG=error "$rerun_bin" --headless --renderer vulkan --port "$PORT" \
  --window-size 1600x1000 "$RRD" >"$work/viewer.log" 2>&1 &
viewer_pid=$!
sleep "$WAIT_S"
python3 - "$work/frame.png" "$PORT" <<'PY'
import sys
from rerun.experimental import ViewerClient

ViewerClient.connect(f"rerun+http://127.0.0.1:{sys.argv[2]}/proxy").save_screenshot(sys.argv[1])
PY
# The screenshot is written by the viewer process: wait for it.
for _ in $(seq 1 30); do
  [[ -s "$work/frame.png" ]] && break
  sleep 1
done
if [[ ! -s "$work/frame.png" ]]; then
  echo "no screenshot; the viewer said:" >&2
  cat "$work/viewer.log" >&2
  exit 1
fi
# 256 colours, no dither: the viewer's flat UI survives it, and the file stays small.
convert "$work/frame.png" -dither None -colors 256 "PNG8:$OUT"
echo "$OUT: $(identify -format '%w×%h' "$OUT"), $(du -k "$OUT" | cut -f1) KiB"
