#!/usr/bin/env bash
# The paper's training plan as a SLURM array on a real single-node SLURM (tools/slurm/up.sh),
# preemption included. As root on Debian; ≤ 5 min; the cluster and every file it made are
# removed whether it passes or fails.
#   1. `throng reproduce --plan --slurm` with a tiny budget (20 updates of 2 envs per run; the six
#      trained agents, so MLP, SARL, DS-RNN and LSTM networks), submitted with --submit;
#   2. while they run, task 4 (LSTM-RL) is preempted with `scontrol requeue` (SIGTERM) and task 3
#      (DS-RNN) is sent the time-limit signal (`scancel --batch --signal=USR1`, what --signal
#      sends); each writes periodic/, is requeued and resumes; its finished metrics.csv must equal
#      an uninterrupted run of its line, timings aside;
#   3. `throng reproduce --models <runs>` collects them, in the authors' CSV schemas;
#   4. the job list with CRLF line ends, and with an `--out=PATH` line: --submit refuses each with
#      one line, and nothing reaches the queue.
set -euo pipefail
cd "$(dirname "$0")/../.."
throng="${THRONG:-${CARGO_TARGET_DIR:-target}/release/throng}"
throng="$(realpath "$throng")"
export THRONG_SLURM_DIR="${THRONG_SLURM_DIR:-/var/spool/throng-slurm}"
work="$(mktemp -d)"
runs="$work/runs"
cleanup() {
  tools/slurm/down.sh || true
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 1' INT TERM
started=$(date +%s)
fail() {
  echo "tools/slurm/test.sh: $*" >&2
  squeue -r 2>/dev/null >&2 || true
  for log in "$runs"/*/seed_*/slurm.out "$runs"/*/seed_*/slurm.err; do
    [ -s "$log" ] && { echo "-- $log" && tail -n 5 "$log"; } >&2
  done
  exit 1
}

tools/slurm/up.sh
export SLURM_CONF="$THRONG_SLURM_DIR/slurm.conf"
steps=81920 # 20 updates × 2 envs × 2048 steps

echo "== 1. the plan as a SLURM array"
"$throng" reproduce --plan --slurm --seeds 42 --timesteps "$steps" --n-envs 2 --cpus 1 \
  --partition debug --time 00:10:00 --runs "$runs"
submitted="$("$throng" reproduce --submit "$runs")"
echo "$submitted"
job="$(sed -nE 's/^submitted job ([0-9]+):.*/\1/p' <<<"$submitted")"
[ -n "$job" ] || fail "no job id in: $submitted"

run_of() { # task → its run folder (the --out of its line)
  local w i
  read -r -a w <<<"$(sed -n "$1p" "$runs/jobs.txt")"
  for ((i = 0; i + 1 < ${#w[@]}; i++)); do
    if [ "${w[i]}" = --out ]; then echo "${w[i + 1]}"; fi
  done
}
rows() { # run folder → metrics.csv rows so far
  if [ -f "$1/metrics.csv" ]; then echo $(($(wc -l <"$1/metrics.csv") - 1)); else echo 0; fi
}
ds_rnn="$(run_of 3)"
lstm="$(run_of 4)"
[[ "$ds_rnn" == */ds_rnn/seed_42 && "$lstm" == */lstm_rl/seed_42 ]] || fail "tasks 3, 4 are not DS-RNN, LSTM-RL"

echo "== 2. preempt task 4 (scontrol requeue) and signal task 3 (scancel --batch --signal=USR1) mid-run"
requeued=0
signalled=0
while :; do
  [ $(($(date +%s) - started)) -lt 270 ] || fail "the array did not finish within 270 s"
  queue="$(squeue -h -r -j "$job" -o '%i %t %r' 2>/dev/null || true)"
  [ -n "$queue" ] || break
  # SLURM holds a requeued job for about 2 min (BeginTime); start it at once
  while read -r id st reason; do
    if [ "$st" = PD ] && [ "$reason" = BeginTime ]; then
      scontrol update JobId="$id" StartTime=now || true
    fi
  done <<<"$queue"
  if [ $requeued = 0 ] && grep -q "^${job}_4 R " <<<"$queue" && [ "$(rows "$lstm")" -ge 2 ] &&
    [ ! -e "$lstm/final" ]; then
    if scontrol requeue "${job}_4"; then
      echo "task 4 running, $(rows "$lstm") of 20 updates: scontrol requeue ${job}_4"
      requeued=1
    fi
  fi
  if [ $signalled = 0 ] && grep -q "^${job}_3 R " <<<"$queue" && [ "$(rows "$ds_rnn")" -ge 2 ] &&
    [ ! -e "$ds_rnn/final" ]; then
    # SLURM 22.05 delivers the signal at once but answers "Job can not be altered now, try
    # again later", and scancel then signals again every few seconds while the job runs (so
    # also its next attempt): one delivery, then scancel is stopped.
    echo "task 3 running, $(rows "$ds_rnn") of 20 updates: scancel --batch --signal=USR1 ${job}_3"
    timeout 3 scancel --batch --signal=USR1 "${job}_3" || true
    signalled=1
  fi
  sleep 0.5
done
[ $requeued = 1 ] && [ $signalled = 1 ] || fail "tasks 3 and 4 finished before they could be preempted"
echo "array $job done after $(($(date +%s) - started)) s"

echo "== every task completed, tasks 3 and 4 after one restart"
scontrol -o show job "$job" >"$work/jobs.txt"
for task in 1 2 3 4 5 6; do
  rec="$(grep -E "ArrayTaskId=$task( |$)" "$work/jobs.txt")" || fail "no record of task $task"
  state="$(grep -oE 'JobState=[A-Z_]+' <<<"$rec")"
  exit_code="$(grep -oE ' ExitCode=[0-9:]+' <<<"$rec")"
  restarts="$(grep -oE 'Restarts=[0-9]+' <<<"$rec")"
  want=0
  if [ "$task" = 3 ] || [ "$task" = 4 ]; then want=1; fi
  [ "$state" = JobState=COMPLETED ] && [ "$exit_code" = " ExitCode=0:0" ] && [ "$restarts" = "Restarts=$want" ] ||
    fail "task $task: $state$exit_code $restarts (want COMPLETED, 0:0, Restarts=$want)"
  out="$(run_of "$task")"
  [ -f "$out/final/checkpoint.toml" ] && [ "$(rows "$out")" = 20 ] ||
    fail "task $task: $out has no final/ or not 20 metrics rows"
  [ -s "$out/slurm.out" ] && [ -f "$out/slurm.err" ] || fail "task $task: no slurm.out/slurm.err in $out"
  echo "task $task: $state $restarts, 20 updates in $out"
done
for out in "$ds_rnn" "$lstm"; do
  grep -q '^stopped (checkpoint written' "$out/slurm.out" || fail "$out/slurm.out: the first attempt did not stop with a checkpoint"
  grep -q ' restart 1, .* --resume$' "$out/slurm.out" || fail "$out/slurm.out: the second attempt did not resume"
  grep -h -E '^(==|stopped|done)' "$out/slurm.out"
done

echo "== the preempted runs equal uninterrupted runs of their lines (timings aside)"
for task in 3 4; do
  read -r -a w <<<"$(sed -n "${task}p" "$runs/jobs.txt")"
  for ((i = 0; i + 1 < ${#w[@]}; i++)); do
    if [ "${w[i]}" = --out ]; then w[i + 1]="$work/uninterrupted/$task"; fi
  done
  "$throng" "${w[@]:1}" | tail -n 1
  python3 - "$(run_of "$task")/metrics.csv" "$work/uninterrupted/$task/metrics.csv" <<'PY'
import csv, sys
def table(path):
    rows = list(csv.DictReader(open(path)))
    timing = lambda c: c == "fps" or c.endswith("_s")
    return [{k: v for k, v in r.items() if not timing(k)} for r in rows]
slurm, plain = table(sys.argv[1]), table(sys.argv[2])
assert len(slurm) == len(plain) == 20, (len(slurm), len(plain))
for a, b in zip(slurm, plain):
    assert a == b, f"update {a['update']}: {a} != {b}"
print(f"{sys.argv[1]}: {len(slurm)} rows × {len(slurm[0])} columns equal the uninterrupted run's")
PY
done

echo "== 3. collect: throng reproduce --models <runs>"
"$throng" reproduce --models "$runs" --seeds 42 --episodes 5 --densities 11 --out "$work/report" \
  2>"$work/collect.err"
if grep -q 'left out' "$work/collect.err"; then
  cat "$work/collect.err" >&2
  fail "an agent was left out of the collection"
fi
python3 tools/check_reproduce_schemas.py "$work/report" 5
echo "== 4. job lists the batch script would read otherwise are refused before sbatch"
# The plan's job list rewritten with CRLF line ends, then with one `--out=PATH` line: --submit
# must refuse each with one line naming the line, and submit nothing.
for variant in crlf out_equals; do
  bad="$work/bad_$variant"
  mkdir -p "$bad"
  cp "$runs/train.sbatch" "$bad/"
  case $variant in
    crlf) sed 's/$/\r/' "$runs/jobs.txt" >"$bad/jobs.txt" ;;
    out_equals) sed '1s/ --out / --out=/' "$runs/jobs.txt" >"$bad/jobs.txt" ;;
  esac
  before="$(squeue -h | wc -l)"
  if said="$("$throng" reproduce --submit "$bad" 2>&1)"; then
    fail "--submit took the $variant job list: $said"
  fi
  echo "$variant: $said"
  [ "$(wc -l <<<"$said")" = 1 ] || fail "$variant: not one line: $said"
  case $variant in
    crlf) grep -q 'line 1 ends in a carriage return' <<<"$said" || fail "crlf: $said" ;;
    out_equals) grep -q 'line 1 writes --out=PATH' <<<"$said" || fail "out_equals: $said" ;;
  esac
  [ "$(squeue -h | wc -l)" = "$before" ] || fail "$variant: a job reached the queue"
done
echo "== SLURM test passed in $(($(date +%s) - started)) s"
