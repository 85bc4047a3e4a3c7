#!/usr/bin/env bash
# A one-node Slurm cluster for the tests, from Debian's slurm-wlm and munge, as root, without
# systemd: munged, slurmctld and slurmd with a generated slurm.conf, everything (keys, state,
# spool, logs, pid files) in one temp folder.
#   tests/slurm/cluster.sh start DIR   starts it; clients need SLURM_CONF=DIR/slurm.conf
#   tests/slurm/cluster.sh stop DIR    stops the three daemons by their pids, removes DIR
#   tests/slurm/cluster.sh run CMD…    start in a new temp folder, run CMD with SLURM_CONF set,
#                                      stop (whatever CMD did), exit with CMD's status
# GUK_SLURM_PORT moves slurmctld (and slurmd, one above) off 6817 so that two clusters can run
# side by side; GUK_SLURM_SCHEDULER_PARAMETERS sets SchedulerParameters (measure_sweep.py with
# sched_min_interval=100000: how much of a point's overhead is the controller's cadence).
set -euo pipefail

sbin_path() { command -v "$1" || echo "/usr/sbin/$1"; }

start() {
  local d="$1"
  mkdir -p "$d"/{munge,state,spool,log}
  chmod 700 "$d/munge"
  local host cpus port
  host="$(hostname -s)"
  cpus="$(nproc)"
  port="${GUK_SLURM_PORT:-6817}"
  # munge: its own key, socket and pid file; --force because it refuses root otherwise.
  dd if=/dev/urandom of="$d/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$d/munge/munge.key"
  "$(sbin_path munged)" --force --key-file="$d/munge/munge.key" \
    --socket="$d/munge/munge.socket" --pid-file="$d/munge/munged.pid" \
    --log-file="$d/log/munged.log" --seed-file="$d/munge/munge.seed"
  cat >"$d/slurm.conf" <<CONF
ClusterName=guktest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
${GUK_SLURM_SCHEDULER_PARAMETERS:+SchedulerParameters=$GUK_SLURM_SCHEDULER_PARAMETERS}
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
MaxArraySize=100001
MaxJobCount=200000
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$d/slurm.conf"
  "$(sbin_path slurmctld)" -f "$d/slurm.conf"
  "$(sbin_path slurmd)" -f "$d/slurm.conf"
  # Ready when the node is idle (a few seconds).
  for _ in $(seq 1 120); do
    if [ "$(sinfo -h -o %T 2>/dev/null | head -n 1)" = "idle" ]; then
      echo "slurm: one node ($host, $cpus CPUs) up; SLURM_CONF=$d/slurm.conf"
      return 0
    fi
    sleep 0.5
  done
  echo "slurm: the node did not come up; logs in $d/log" >&2
  tail -n 20 "$d"/log/*.log >&2 || true
  return 1
}

stop() {
  local d="$1"
  local pids=()
  for f in "$d/slurmd.pid" "$d/slurmctld.pid" "$d/munge/munged.pid"; do
    [ -f "$f" ] && pids+=("$(cat "$f")")
  done
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  rm -rf "$d"
}

case "${1:-}" in
  start) start "$2" ;;
  stop) stop "$2" ;;
  run)
    shift
    d="$(mktemp -d /tmp/guk-slurm.XXXXXX)"
    trap 'stop "$d"' EXIT
    start "$d"
    export SLURM_CONF="$d/slurm.conf"
    set +e
    "$@"
    status=$?
    set -e
    exit "$status"
    ;;
  *) echo "usage: $0 start DIR | stop DIR | run CMD..." >&2; exit 2 ;;
esac
