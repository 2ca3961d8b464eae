#!/usr/bin/env bash
# Stops what start_slurm.sh DIR started: first every job of that private cluster (scancel, so that
# no slurmstepd outlives its daemon), then slurmd, slurmctld and munged by the process ids in
# DIR/run/*.pid (SIGTERM, then SIGKILL after 5 s).
#   tests/farm/stop_slurm.sh DIR
set -u
DIR=${1:?usage: stop_slurm.sh DIR}
stop() {
  local pidfile="$DIR/run/$1.pid"
  [ -f "$pidfile" ] || return 0
  local pid
  pid=$(cat "$pidfile")
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null
}
if [ -f "$DIR/slurm.conf" ] && [ -f "$DIR/run/slurmctld.pid" ]; then
  export SLURM_CONF="$DIR/slurm.conf"
  scancel --full --quiet --user="$(id -un)" 2>/dev/null
  for _ in $(seq 50); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
    sleep 0.2
  done
fi
stop slurmd
stop slurmctld
stop munged
exit 0
