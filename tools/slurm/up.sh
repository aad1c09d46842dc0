#!/usr/bin/env bash
# Brings up a single-node SLURM on this Debian machine, as root and without systemd: installs
# slurm-wlm and munge from the distribution, generates a munge key, writes a minimal slurm.conf
# for this host (its CPUs and memory, one partition `debug`), starts munged, slurmctld and slurmd,
# and waits until `sinfo` shows the node idle. Everything it writes lives in $THRONG_SLURM_DIR
# (default /var/spool/throng-slurm); tools/slurm/down.sh stops the daemons and removes it.
#
# Clients find this cluster through SLURM_CONF: `export SLURM_CONF=$THRONG_SLURM_DIR/slurm.conf`.
set -euo pipefail
dir="${THRONG_SLURM_DIR:-/var/spool/throng-slurm}"
if [ "$(id -u)" != 0 ]; then
  echo "tools/slurm/up.sh: run as root (it installs packages and starts daemons)" >&2
  exit 1
fi
if [ -e "$dir/slurm.conf" ]; then
  echo "tools/slurm/up.sh: $dir already holds a cluster; run tools/slurm/down.sh first" >&2
  exit 1
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "== apt-get install slurm-wlm munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

mkdir -p "$dir"/{ctld,slurmd,munge}
chmod 700 "$dir/munge"
host="$(hostname -s)"
cpus="$(nproc)"
# slurmd refuses a node that claims more memory than it has: leave 5 % for the system
mem_mb="$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 * 0.95 }' /proc/meminfo)"

echo "== munged (a key generated for this cluster)"
mungekey --create --keyfile="$dir/munge/munge.key" --force
chmod 400 "$dir/munge/munge.key"
# munged's socket is where SLURM's auth/munge looks for it by default
if [ ! -d /run/munge ]; then
  mkdir -p /run/munge
  touch "$dir/munge/created-run-munge"
fi
munged --force --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed"

echo "== slurm.conf: node $host, $cpus CPUs, $mem_mb MB"
cat >"$dir/slurm.conf" <<CONF
# single-node SLURM for throng's tests (tools/slurm/up.sh)
ClusterName=throng
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/slurmd
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
KillWait=30
MinJobAge=600
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"

echo "== slurmctld, slurmd"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"

for _ in $(seq 60); do
  if [ "$(sinfo -h -n "$host" -o %t 2>/dev/null)" = idle ]; then
    sinfo
    echo "== $(sinfo --version) up: export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 1
done
echo "tools/slurm/up.sh: node $host not idle after 60 s; see $dir/slurmctld.log and $dir/slurmd.log" >&2
sinfo >&2 || true
exit 1
