#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, for tests/test_slurm.py (and for trying the SLURM
# profile by hand): installs munge, slurmctld, slurmd and the client tools from Debian if they
# are missing, writes a slurm.conf for this host (all its CPUs, one partition "debug"), and
# starts munged, slurmctld and slurmd (srun's MPI plugin: pmix, which Debian's Open MPI speaks). Accounting is off (no slurmdbd, no database): job states
# come from squeue and scontrol, which keep a finished job for MinJobAge = 86400 s (a day:
# with 900 s a test pipeline slowed to 21 minutes by a loaded machine lost its first jobs'
# records before the test read them; 0, "never purge", is refused by Debian's slurmctld,
# which then takes 2 s), so the profile's status command is squeue (profiles/slurm). Idempotent; needs root.
#   tests/cluster/start-slurm.sh      # prints the node's line of `sinfo` when it is up
#   tests/cluster/stop-slurm.sh
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  echo "start-slurm: needs root (apt-get, daemons)" >&2
  exit 2
fi
export DEBIAN_FRONTEND=noninteractive
missing=()
# libpmix-dev: slurm's mpi/pmix plugin loads libpmix.so, so that `srun -n N` starts Open MPI ranks.
for pkg in munge slurmctld slurmd slurm-client libpmix-dev; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null \
    || { apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null; }
fi

# munge: a key, its folders, the daemon (as root with --force: no init system here).
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
if [ ! -s /etc/munge/munge.key ]; then
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chmod 0400 /etc/munge/munge.key
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0755 /run/munge
if ! pgrep -x munged >/dev/null; then
  munged --force
fi

host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<CONF
# Written by nutshake's tests/cluster/start-slurm.sh: one node, this host.
ClusterName=nutshake-test
SlurmctldHost=${host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=pmix
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=86400
KillWait=5
OverTimeLimit=0
InactiveLimit=0
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${mem} State=UNKNOWN
PartitionName=debug Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF

# Daemons left running by an earlier start read this slurm.conf again.
pgrep -x slurmctld >/dev/null && { scontrol reconfigure >/dev/null 2>&1 || true; }
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
for _ in $(seq 60); do
  # Up: idle, mixed or allocated, and responding (no "*" after the state).
  if sinfo -h -N -o "%N %T %c" 2>/dev/null | grep -Eq " (idle|mixed|allocated) "; then
    sinfo -h -N -o "%N %T %c"
    exit 0
  fi
  scontrol update nodename="${host}" state=resume >/dev/null 2>&1 || true
  sleep 1
done
echo "start-slurm: the node did not come up; see /var/log/slurm/" >&2
sinfo -N >&2 || true
exit 1
