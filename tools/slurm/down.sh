#!/usr/bin/env bash
# Tears down the cluster of tools/slurm/up.sh: cancels its jobs, stops slurmd, slurmctld and
# munged (by their pid files) and removes $THRONG_SLURM_DIR. Safe to run twice, or after a
# half-finished up.sh.
set -uo pipefail
dir="${THRONG_SLURM_DIR:-/var/spool/throng-slurm}"
[ -d "$dir" ] || exit 0
export SLURM_CONF="$dir/slurm.conf"

if [ -f "$dir/slurmctld.pid" ] && command -v squeue >/dev/null; then
  jobs="$(squeue -h -o %F 2>/dev/null | sort -u | tr '\n' ' ')"
  if [ -n "$jobs" ]; then
    echo "== scancel $jobs"
    # shellcheck disable=SC2086
    scancel $jobs 2>/dev/null
    for _ in $(seq 45); do
      [ -z "$(squeue -h 2>/dev/null)" ] && break
      sleep 1
    done
  fi
fi

stop() { # name, pid file
  local pid
  [ -f "$2" ] || return 0
  pid="$(cat "$2")"
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid"
    for _ in $(seq 30); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.5
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "== $1 ($pid) still running after 15 s: SIGKILL"
      kill -KILL "$pid"
    fi
  fi
}
stop slurmd "$dir/slurmd.pid"
stop slurmctld "$dir/slurmctld.pid"
stop munged "$dir/munge/munged.pid"
if [ -f "$dir/munge/created-run-munge" ]; then
  rm -rf /run/munge
fi
rm -rf "$dir"
echo "== SLURM down, $dir removed"
