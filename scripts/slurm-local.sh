#!/usr/bin/env bash
# A single-node Slurm cluster on 127.0.0.1 for tests and trials (issue 14):
#   scripts/slurm-local.sh start   starts munged, slurmctld and slurmd; prints the line to eval
#                                  (export SLURM_CONF=...) and waits until the node is idle
#   scripts/slurm-local.sh stop    stops exactly the processes it started (by their pid files)
#   scripts/slurm-local.sh env     prints the export line again
# No accounting; everything (keys, confs, state, spool, logs, pids, sockets) lives under one
# folder, UAVRHC_SLURM_DIR (default /tmp/uavrhc-slurm-$UID). Ports UAVRHC_SLURM_PORT and the
# next one (default 16817). Runs as root (Debian 12's slurm-wlm and munge; TOOLCHAIN.md).
set -euo pipefail

base=${UAVRHC_SLURM_DIR:-/tmp/uavrhc-slurm-$(id -u)}
port=${UAVRHC_SLURM_PORT:-16817}
host=$(hostname -s)
cpus=${UAVRHC_SLURM_CPUS:-$(nproc)}
conf=$base/slurm.conf
socket=$base/munge/munge.socket

die() { echo "slurm-local.sh: $*" >&2; exit 1; }

stop_pid() {  # stop_pid NAME PIDFILE
  local file=$2 pid
  [ -f "$file" ] || return 0
  pid=$(cat "$file")
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid"
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then kill -9 "$pid"; fi
    echo "slurm-local.sh: stopped $1 (pid $pid)"
  fi
  rm -f "$file"
}

case ${1:-} in
  start)
    for p in munged mungekey slurmctld slurmd sinfo; do
      command -v "$p" >/dev/null 2>&1 || [ -x "/usr/sbin/$p" ] ||
        die "$p not found (Debian: apt-get install slurm-wlm munge)"
    done
    [ "$(id -u)" -eq 0 ] || die "must run as root (slurmd)"
    if [ -f "$base/slurmctld.pid" ] && kill -0 "$(cat "$base/slurmctld.pid")" 2>/dev/null; then
      die "already running under $base (stop it first)"
    fi
    mkdir -p "$base"/{munge,state,spool,log}
    chmod 700 "$base/munge"
    [ -f "$base/munge/munge.key" ] || /usr/sbin/mungekey --create --keyfile="$base/munge/munge.key"
    chmod 600 "$base/munge/munge.key"
    /usr/sbin/munged --socket="$socket" --key-file="$base/munge/munge.key" \
      --pid-file="$base/munged.pid" --log-file="$base/log/munged.log" \
      --seed-file="$base/munge/munge.seed" --force
    cat >"$conf" <<CONF
ClusterName=uavrhc-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmUser=root
SlurmdUser=root
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
StateSaveLocation=$base/state
SlurmdSpoolDir=$base/spool
SlurmctldPidFile=$base/slurmctld.pid
SlurmdPidFile=$base/slurmd.pid
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=8000 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF=$conf
    /usr/sbin/slurmctld -f "$conf"
    /usr/sbin/slurmd -f "$conf"
    for _ in $(seq 100); do
      if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
        echo "export SLURM_CONF=$conf"
        exit 0
      fi
      sleep 0.2
    done
    die "the node did not come up within 20 s; see $base/log/"
    ;;
  stop)
    stop_pid slurmd "$base/slurmd.pid"
    stop_pid slurmctld "$base/slurmctld.pid"
    stop_pid munged "$base/munged.pid"
    ;;
  env)
    echo "export SLURM_CONF=$conf"
    ;;
  *)
    echo "usage: $0 start|stop|env" >&2
    exit 2
    ;;
esac
