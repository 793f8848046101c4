#!/usr/bin/env bash
# Stops the one-node test cluster of tests/cluster/start-slurm.sh (jobs, slurmd, slurmctld,
# munged). The packages and /etc/slurm/slurm.conf stay.
set -u
scancel --user=root >/dev/null 2>&1 || true
for daemon in slurmd slurmctld munged; do
  pkill -x "$daemon" 2>/dev/null || true
done
for _ in $(seq 20); do
  if ! pgrep -x slurmd >/dev/null && ! pgrep -x slurmctld >/dev/null && ! pgrep -x munged >/dev/null; then
    exit 0
  fi
  sleep 0.5
done
for daemon in slurmd slurmctld munged; do   # still there after 10 s: kill
  pkill -9 -x "$daemon" 2>/dev/null || true
done
exit 0
