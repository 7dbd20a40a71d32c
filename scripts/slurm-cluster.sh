#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, without systemd: for the
# tests (CTest label `slurm`) and for trying `uavform study slurm --submit` or
# `uavform render --slurm --submit` before using a real cluster.
#
#   scripts/slurm-cluster.sh start  [DIR]   start it (a running one in DIR is stopped first)
#   scripts/slurm-cluster.sh stop   [DIR]   stop it, by the recorded pids
#   scripts/slurm-cluster.sh status [DIR]   what runs; exit 0 when the node is up
#
# DIR, the cluster's private folder, defaults to $UAVFORM_SLURM_DIR or
# /tmp/uavform-slurm; every directory above it needs o+x (munged runs as the
# munge user and must reach its socket). It holds munge/ (munged's key,
# socket, pid, seed and log, owned by munge), slurm.conf, state/, spool/,
# run/ (pid files) and log/. Clients need SLURM_CONF=DIR/slurm.conf; `start`
# prints that line and also writes it to DIR/env; when this machine cannot
# run a cluster, DIR/unavailable says why.
#
# The daemons: munged as the munge user with --origin=127.0.0.1; slurmctld
# and slurmd as root with ports on 127.0.0.1 (the first two free ports from
# $UAVFORM_SLURM_PORT, default 6817), the node line from `slurmd -C`,
# proctrack/linuxproc, task/none, no accounting, and MinJobAge=4 with
# batch_sched_delay=0 so that small arrays finish in seconds. Each start
# begins from fresh state (job ids restart at 1). Every wait is bounded
# (30 s) and checks that the daemon it waits for is still alive.
#
# Exit status: 0 done; 1 a failure (the reason and the log's last lines on
# stderr); 77 this machine cannot run it (not root, or the Debian packages
# slurmctld slurmd slurm-client munge are missing: scripts/setup.sh installs
# them).
set -euo pipefail

usage() { echo "usage: $0 start|stop|status [DIR]" >&2; exit 2; }
[ $# -ge 1 ] && [ $# -le 2 ] || usage
action=$1
dir=${2:-${UAVFORM_SLURM_DIR:-/tmp/uavform-slurm}}
case "$dir" in /*) ;; *) dir="$PWD/$dir" ;; esac
conf="$dir/slurm.conf"
export SLURM_CONF="$conf"

say() { echo "slurm-cluster: $*"; }
fail() { echo "slurm-cluster: $*" >&2; exit 1; }
# Exit 77, with the reason also in DIR/unavailable (the tests quote it when they skip).
cannot() {
  echo "slurm-cluster: cannot run a cluster here: $*" >&2
  mkdir -p "$dir" 2>/dev/null && echo "$*" > "$dir/unavailable" 2>/dev/null || true
  exit 77
}

# The number in a pid file (nothing when the daemon has just removed it).
read_pid() { tr -dc '0-9' 2>/dev/null < "$1" || true; }

# The pid in FILE if that process is alive, runs BINARY and is not a zombie
# (PID 1 may reap late); else nothing.
live_pid() {
  local file=$1 binary=$2 pid state
  [ -r "$file" ] || return 1
  pid=$(read_pid "$file")
  [ -n "$pid" ] || return 1
  [ "$(readlink "/proc/$pid/exe" 2>/dev/null)" = "$binary" ] || return 1
  state=$(sed 's/^.*) //' "/proc/$pid/stat" 2>/dev/null | cut -c1)
  [ -n "$state" ] && [ "$state" != Z ]
}

# name, pid file, binary of each daemon, in start order (Debian installs
# slurmctld and slurmd as alternatives: /proc/PID/exe names the real file).
daemons() {
  echo "munged $dir/munge/munged.pid $(readlink -f /usr/sbin/munged)"
  echo "slurmctld $dir/run/slurmctld.pid $(readlink -f /usr/sbin/slurmctld)"
  echo "slurmd $dir/run/slurmd.pid $(readlink -f /usr/sbin/slurmd)"
}

# Jobs still queued or running (a test that failed half-way) are cancelled
# first, so that no job step outlives the daemons; bounded, 10 s.
cancel_jobs() {
  live_pid "$dir/run/slurmctld.pid" "$(readlink -f /usr/sbin/slurmctld)" || return 0
  [ -r "$conf" ] || return 0
  local jobs i
  jobs=$(timeout 5 squeue -h -o %F 2>/dev/null | sort -u | tr '\n' ' ')
  [ -n "${jobs// /}" ] || return 0
  echo "slurm-cluster: cancelling jobs $jobs" >&2
  # shellcheck disable=SC2086
  timeout 5 scancel $jobs 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do
    [ -z "$(timeout 5 squeue -h -t PD,R,CG -o %i 2>/dev/null)" ] && return 0
    sleep 0.1
  done
  echo "slurm-cluster: jobs still there after 10 s: $(timeout 5 squeue -h -o '%i %T' | tr '\n' ' ')" >&2
}

stop_cluster() {
  local name file binary pids=() pid
  cancel_jobs
  while read -r name file binary; do
    if live_pid "$file" "$binary"; then
      pid=$(read_pid "$file")
      pids+=("$pid")
      kill -TERM "$pid" 2>/dev/null || true
    fi
  done < <(daemons)
  local i
  for ((i = 0; i < 100; i++)); do
    local alive=0
    while read -r name file binary; do
      if live_pid "$file" "$binary"; then alive=1; fi
    done < <(daemons)
    [ $alive -eq 0 ] && break
    sleep 0.1
  done
  while read -r name file binary; do
    if live_pid "$file" "$binary"; then
      pid=$(read_pid "$file")
      echo "slurm-cluster: $name (pid $pid) ignored SIGTERM for 10 s: SIGKILL" >&2
      kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$file"
  done < <(daemons)
  echo ${#pids[@]}
}

# Waits up to 30 s for COMMAND to succeed while the daemon NAME (pid file,
# binary) lives; shows LOG's last lines when it does not.
wait_for() {
  local what=$1 name=$2 file=$3 binary=$4 log=$5
  shift 5
  local i
  for ((i = 0; i < 300; i++)); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    # The pid file appears once the daemon has forked; give it a moment.
    if [ $i -ge 20 ] && ! live_pid "$file" "$binary"; then
      echo "slurm-cluster: $name exited while waiting for $what; the end of $log:" >&2
      tail -n 5 "$log" >&2 2>/dev/null || true
      return 1
    fi
    sleep 0.1
  done
  echo "slurm-cluster: $what: not after 30 s; the end of $log:" >&2
  tail -n 5 "$log" >&2 2>/dev/null || true
  return 1
}

port_free() { ! (exec 3<> "/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

node_idle() { [ "$(sinfo -h -n "$node" -o %t 2>/dev/null)" = idle ]; }
ctld_up() { timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; }
munge_ok() { munge -n -S "$dir/munge/munge.socket" | unmunge -S "$dir/munge/munge.socket"; }

write_conf() {
  local ctld_port=$1 slurmd_port=$2
  {
    echo "# Written by scripts/slurm-cluster.sh: a single-node cluster on 127.0.0.1."
    echo "ClusterName=uavform"
    echo "SlurmctldHost=$host(127.0.0.1)"
    echo "SlurmctldPort=$ctld_port"
    echo "SlurmdPort=$slurmd_port"
    echo "AuthType=auth/munge"
    echo "CredType=cred/munge"
    echo "AuthInfo=socket=$dir/munge/munge.socket"
    echo "SlurmUser=root"
    echo "SlurmdUser=root"
    echo "StateSaveLocation=$dir/state"
    echo "SlurmdSpoolDir=$dir/spool"
    echo "SlurmctldPidFile=$dir/run/slurmctld.pid"
    echo "SlurmdPidFile=$dir/run/slurmd.pid"
    echo "SlurmctldLogFile=$dir/log/slurmctld.log"
    echo "SlurmdLogFile=$dir/log/slurmd.log"
    echo "ProctrackType=proctrack/linuxproc"
    echo "TaskPlugin=task/none"
    echo "JobAcctGatherType=jobacct_gather/none"
    echo "AccountingStorageType=accounting_storage/none"
    echo "SelectType=select/cons_tres"
    echo "SelectTypeParameters=CR_Core"
    echo "ReturnToService=2"
    echo "MailProg=/bin/true"
    echo "MpiDefault=none"
    # Finished jobs leave squeue after 4 s; tasks beyond the free CPUs start
    # as soon as CPUs free up; a job whose dependency failed is cancelled.
    echo "MinJobAge=4"
    echo "SchedulerParameters=batch_sched_delay=0"
    echo "DependencyParameters=kill_invalid_depend"
    echo "$node_line NodeAddr=127.0.0.1 State=UNKNOWN"
    echo "PartitionName=uavform Nodes=$node Default=YES MaxTime=INFINITE State=UP"
  } > "$conf"
}

start_cluster() {
  mkdir -p "$dir"
  rm -f "$dir/env" "$dir/unavailable"
  [ "$(id -u)" -eq 0 ] || cannot "starting the daemons needs root (any user can submit once it runs)"
  local b
  for b in /usr/sbin/munged /usr/bin/munge /usr/bin/unmunge /usr/sbin/slurmctld /usr/sbin/slurmd /usr/bin/sbatch \
           /usr/bin/sinfo /usr/bin/scontrol /usr/bin/setpriv; do
    [ -x "$b" ] || cannot "$b is missing (Debian packages slurmctld slurmd slurm-client munge; scripts/setup.sh installs them)"
  done
  id munge >/dev/null 2>&1 || cannot "there is no munge user (Debian package munge)"
  local t0
  t0=$(date +%s.%N)
  stop_cluster >/dev/null
  host=$(hostname -s)
  node_line=$(slurmd -C | head -n 1)
  case "$node_line" in NodeName=*) ;; *) fail "slurmd -C printed no node line: $node_line" ;; esac
  node=$(sed 's/^NodeName=\([^ ]*\).*/\1/' <<< "$node_line")

  # Fresh state: job ids restart at 1.
  mkdir -p "$dir"
  chmod 0755 "$dir"
  rm -rf "$dir/state" "$dir/spool" "$dir/run" "$dir/log" "$dir/munge"
  mkdir -p "$dir/state" "$dir/spool" "$dir/run" "$dir/log" "$dir/munge"
  chown munge:munge "$dir/munge"
  chmod 0711 "$dir/munge"
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chown munge:munge "$dir/munge/munge.key"
  chmod 0400 "$dir/munge/munge.key"
  setpriv --reuid=munge --regid=munge --init-groups -- /usr/sbin/munged \
    --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
    --seed-file="$dir/munge/munged.seed" --log-file="$dir/munge/munged.log" --origin=127.0.0.1 \
    </dev/null >>"$dir/log/munged.out" 2>&1 || { tail -n 5 "$dir/log/munged.out" "$dir/munge/munged.log" >&2 2>/dev/null; fail "munged did not start"; }
  wait_for "munge credentials" munged "$dir/munge/munged.pid" "$(readlink -f /usr/sbin/munged)" "$dir/munge/munged.log" munge_ok || fail "munged is not working"

  # A taken port makes slurmctld exit at once: then try the next two.
  local port=${UAVFORM_SLURM_PORT:-6817} attempt
  for ((attempt = 0; attempt < 5; attempt++)); do
    while ! port_free "$port" || ! port_free $((port + 1)); do
      port=$((port + 2))
      [ "$port" -lt 65000 ] || fail "no two free ports on 127.0.0.1"
    done
    write_conf "$port" $((port + 1))
    : > "$dir/log/slurmctld.log"
    /usr/sbin/slurmctld -f "$conf" -i </dev/null >>"$dir/log/slurmctld.out" 2>&1 || true
    if wait_for "the controller" slurmctld "$dir/run/slurmctld.pid" "$(readlink -f /usr/sbin/slurmctld)" "$dir/log/slurmctld.log" ctld_up; then
      break
    fi
    if grep -q 'Address already in use' "$dir/log/slurmctld.log" "$dir/log/slurmctld.out" 2>/dev/null; then
      say "port $port is taken, trying $((port + 2))"
      port=$((port + 2))
      continue
    fi
    stop_cluster >/dev/null
    fail "slurmctld did not come up"
  done
  ctld_up || { stop_cluster >/dev/null; fail "slurmctld did not come up on 5 pairs of ports from ${UAVFORM_SLURM_PORT:-6817}"; }
  /usr/sbin/slurmd -f "$conf" -N "$node" </dev/null >>"$dir/log/slurmd.out" 2>&1 || true
  if ! wait_for "node $node to be idle" slurmd "$dir/run/slurmd.pid" "$(readlink -f /usr/sbin/slurmd)" "$dir/log/slurmd.log" node_idle; then
    stop_cluster >/dev/null
    fail "slurmd did not come up"
  fi
  echo "SLURM_CONF=$conf" > "$dir/env"
  rm -f "$dir/unavailable"
  say "up in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s: node $node idle ($(sed 's/^NodeName=[^ ]* //' <<< "$node_line")), controller 127.0.0.1:$port"
  echo "export SLURM_CONF=$conf"
}

status_cluster() {
  local name file binary up=1
  while read -r name file binary; do
    if live_pid "$file" "$binary"; then
      say "$name running (pid $(read_pid "$file"))"
    else
      say "$name not running"
      up=0
    fi
  done < <(daemons)
  if [ $up -eq 1 ] && [ -r "$conf" ]; then
    sinfo -h -o 'node %N: %t, %c CPUs, partition %P' || up=0
  fi
  [ $up -eq 1 ]
}

case "$action" in
  start) start_cluster ;;
  stop)
    n=$(stop_cluster)
    say "stopped $n daemons in $dir"
    ;;
  status) status_cluster ;;
  *) usage ;;
esac
