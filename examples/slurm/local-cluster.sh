#!/usr/bin/env bash
# A one-node Slurm on this machine, to try the example (and for `.ci/run`): installs Debian's
# slurm-wlm and munge if missing, writes a minimal slurm.conf for this host, starts munged,
# slurmctld and slurmd as plain daemons (no systemd needed) and waits until the node is idle.
# Run as root; running it again restarts the daemons with a fresh configuration.
#   examples/slurm/local-cluster.sh          start (or restart) the cluster
#   examples/slurm/local-cluster.sh stop     stop the daemons
# State and logs go under SLURM_LOCAL_DIR (default /var/tmp/stride-slurm).
set -euo pipefail

dir=${SLURM_LOCAL_DIR:-/var/tmp/stride-slurm}
conf=/etc/slurm/slurm.conf

stop() {
  # Only the daemons this script started, by the pid files it asked them to write.
  for pid_file in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    if [ -s "$pid_file" ]; then
      pid=$(cat "$pid_file")
      if kill "$pid" 2>/dev/null; then
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      fi
      rm -f "$pid_file"
    fi
  done
}

if [ "${1:-}" = stop ]; then
  stop
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "local-cluster.sh: run as root (it installs packages and starts the Slurm daemons)" >&2
  exit 1
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
  || ! command -v munged >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

marker="# Written by examples/slurm/local-cluster.sh"
if [ -e "$conf" ] && [ "$(head -c ${#marker} "$conf")" != "$marker" ]; then
  echo "local-cluster.sh: $conf is not ours (a real cluster's?); not touching it" >&2
  exit 1
fi

stop
mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/munge" /etc/slurm

# munge: a key of its own, its socket directory, run as the munge user the package created.
if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
mkdir -p /run/munge /var/lib/munge /var/log/munge
chown munge:munge /etc/munge /etc/munge/munge.key /run/munge /var/lib/munge /var/log/munge \
  "$dir/munge"
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0755 /run/munge
chmod 0400 /etc/munge/munge.key
runuser -u munge -- munged --pid-file="$dir/munge/munged.pid"

host=$(hostname -s)
cpus=$(nproc)
cat >"$conf" <<EOF
$marker: one node, no accounting, no cgroups; the
# loopback address, so the host name need not resolve.
ClusterName=stride-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1024 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -c
slurmd

for _ in $(seq 120); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  if [ "$state" = idle ]; then
    echo "local-cluster.sh: node $host idle with $cpus CPUs (logs in $dir/log)"
    exit 0
  fi
  sleep 0.5
done
echo "local-cluster.sh: node $host is not idle after 60 s (state: ${state:-none}); see $dir/log" >&2
exit 1
