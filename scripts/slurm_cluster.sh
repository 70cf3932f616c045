#!/usr/bin/env bash
# A single-node Slurm cluster on localhost, for the farm tests and trying
# `skelray submit` by hand: munged, slurmctld and slurmd run as root with
# every key, socket, state folder, log and pid file under DIR (no systemd,
# nothing under /etc, /run or /var).
#
#   scripts/slurm_cluster.sh start  [DIR]   start it (says so if it is up already)
#   scripts/slurm_cluster.sh stop   [DIR]   cancel its jobs, stop what start started (safe twice)
#   scripts/slurm_cluster.sh status [DIR]   exit 0 if it is up and the node answers
#
# DIR defaults to $SKELRAY_SLURM_DIR, else ${TMPDIR:-/tmp}/skelray-slurm.
# Clients find the cluster through SLURM_CONF: `start` prints the export
# line and writes it to DIR/env.sh (`. DIR/env.sh; sinfo`).
#
# Exit codes: 0 done, 1 failed (the daemons' logs are printed), 2 usage,
# 3 Slurm or MUNGE is not installed (the tests skip on that alone).
#
# The cluster's own munged listens on DIR/munge/munge.socket.2, which
# slurm.conf names (AuthInfo=socket=..., used by auth/munge and
# cred/munge alike), so it neither needs nor disturbs a system munged. The
# ports are the first free pair from 6817 (slurmctld) and 6818 (slurmd), so
# clusters in two folders can run side by side.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop|status [DIR]" >&2
  exit 2
}
(($# >= 1 && $# <= 2)) || usage
action=$1
dir=${2:-${SKELRAY_SLURM_DIR:-${TMPDIR:-/tmp}/skelray-slurm}}
case "$action" in start | stop | status) ;; *) usage ;; esac
dir=$(realpath -m -- "$dir")
conf=$dir/slurm.conf
# munged also refuses a socket below a folder others cannot pass through
# (o+x): a DIR inside a private folder (mktemp -d makes them 0700, and a
# checkout may live in one) gets its socket in a folder of its own in /tmp.
socket_dir=$dir/munge
p=$(dirname -- "$dir")
while [ "$p" != / ]; do
  if [ -d "$p" ] && [ -z "$(find "$p" -maxdepth 0 -perm -o+x)" ]; then
    socket_dir=/tmp/skelray-munge-$(printf '%s' "$dir" | cksum | cut -d' ' -f1)
    break
  fi
  p=$(dirname -- "$p")
done
socket=$socket_dir/munge.socket.2
timeout=${SLURM_CLUSTER_TIMEOUT:-60}  # seconds start waits for the node to be idle

say() { echo "slurm_cluster: $*"; }
die() {
  echo "slurm_cluster: error: $*" >&2
  exit 1
}

# The pid in pid file $1 if that process is alive, is program $2 and was
# started for this DIR (its command line names it), else nothing.
live_pid() {
  local file=$1 program=$2 pid argv
  [ -r "$file" ] || return 0
  pid=$(tr -dc 0-9 <"$file")
  [ -n "$pid" ] || return 0
  argv=$(tr '\0' '\n' <"/proc/$pid/cmdline" 2>/dev/null) || return 0
  [ "$(basename -- "$(head -n 1 <<<"$argv")")" = "$program" ] || return 0
  grep -qF -- "$dir/" <<<"$argv" && echo "$pid"
  return 0
}

# Whether the node answers as a usable node of this cluster.
node_up() {
  local state
  state=$(SLURM_CONF=$conf timeout 10 sinfo -h -n localhost -o %t 2>/dev/null) || return 1
  case "$state" in idle* | mix* | alloc* | comp*) return 0 ;; *) return 1 ;; esac
}

running() {
  [ -n "$(live_pid "$dir/munge/munged.pid" munged)" ] &&
    [ -n "$(live_pid "$dir/slurmctld.pid" slurmctld)" ] &&
    [ -n "$(live_pid "$dir/slurmd.pid" slurmd)" ] && node_up
}

print_logs() {
  local f
  for f in "$dir/munge/munged.log" "$dir/log/slurmctld.log" "$dir/log/slurmd.log"; do
    [ -e "$f" ] || continue
    echo "==== $f (last 40 lines)" >&2
    tail -n 40 "$f" >&2
  done
}

# Whether nothing listens on TCP port $1.
port_free() { [ -z "$(ss -Htln "sport = :$1" 2>/dev/null)" ]; }

# Stops the daemon in pid file $1 running $2: TERM, then KILL after 10 s.
stop_daemon() {
  local file=$1 program=$2 pid i
  pid=$(live_pid "$file" "$program")
  if [ -n "$pid" ]; then
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do
      [ -d "/proc/$pid" ] || break
      sleep 0.1
    done
    if [ -d "/proc/$pid" ]; then
      say "$program ($pid) did not stop on TERM; killing it"
      kill -KILL "$pid" 2>/dev/null || true
    fi
    say "stopped $program ($pid)"
  fi
  rm -f -- "$file"
}

do_stop() {
  if [ -n "$(live_pid "$dir/slurmctld.pid" slurmctld)" ] && [ -e "$conf" ]; then
    # Jobs first, so no task outlives its slurmd: the running ones get
    # SIGTERM, then SIGKILL after KillWait.
    SLURM_CONF=$conf timeout 10 scancel --user="$(id -un)" 2>/dev/null || true
    local i
    for ((i = 0; i < 100; i++)); do
      [ -z "$(SLURM_CONF=$conf timeout 10 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  stop_daemon "$dir/slurmd.pid" slurmd
  stop_daemon "$dir/slurmctld.pid" slurmctld
  stop_daemon "$dir/munge/munged.pid" munged
  rm -f -- "$dir/env.sh"
}

do_status() {
  local name file pid up=0
  for name in munged slurmctld slurmd; do
    file=$dir/$name.pid
    [ "$name" = munged ] && file=$dir/munge/munged.pid
    pid=$(live_pid "$file" "$name")
    if [ -n "$pid" ]; then say "$name running ($pid)"; else say "$name not running"; up=1; fi
  done
  if ((up == 0)) && node_up; then
    SLURM_CONF=$conf sinfo
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  say "not up in $dir"
  return 1
}

write_conf() {
  local ctld_port=$1 slurmd_port=$2 cpus memory
  cpus=$(nproc)
  memory=$(awk '/^MemTotal:/ {print int($2 / 1024)}' /proc/meminfo)
  cat >"$conf.tmp" <<EOF
# A single-node cluster on localhost, written by scripts/slurm_cluster.sh.
ClusterName=skelray
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# Several array tasks at once, each on its own CPUs.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# A node that went down comes back as soon as its slurmd registers.
ReturnToService=2
# Ended jobs stay in \`scontrol show job\` for 5 minutes.
MinJobAge=300
# Tasks get 5 s between SIGTERM and SIGKILL on scancel.
KillWait=5
MailProg=/bin/true
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=localhost CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  mv -f -- "$conf.tmp" "$conf"
}

do_start() {
  local p
  for p in munged mungekey munge slurmctld slurmd sinfo sbatch scontrol scancel squeue; do
    if ! command -v "$p" >/dev/null; then
      echo "slurm_cluster: Slurm is not installed: no '$p' on the PATH (Debian: apt-get install slurm-wlm munge)" >&2
      exit 3
    fi
  done
  command -v ss >/dev/null || die "no 'ss' on the PATH (Debian: apt-get install iproute2)"
  ((${#socket} < 108)) || die "'$socket' is too long for a socket path (at most 107 bytes); choose a shorter DIR"
  if running; then
    say "already running in $dir"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  # Whatever is left of an earlier start (a daemon that died) goes first.
  do_stop >/dev/null
  mkdir -p -- "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
  # munged refuses a key, socket folder or log that others could write,
  # and a socket folder that others cannot enter.
  mkdir -p -- "$socket_dir"
  chmod 0755 -- "$dir" "$dir/munge" "$socket_dir"
  if [ ! -s "$dir/munge/munge.key" ]; then
    mungekey --create --keyfile="$dir/munge/munge.key" || die "mungekey could not create $dir/munge/munge.key"
  fi
  chmod 0600 -- "$dir/munge/munge.key"
  munged --key-file="$dir/munge/munge.key" --socket="$socket" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" ||
    { print_logs; die "munged did not start"; }
  local i ok=0
  for ((i = 0; i < 50; i++)); do
    if munge -n --socket="$socket" 2>/dev/null | unmunge --socket="$socket" >/dev/null 2>&1; then
      ok=1
      break
    fi
    sleep 0.1
  done
  ((ok)) || { print_logs; do_stop >/dev/null; die "munged does not answer on $socket"; }

  local ctld_port=6817
  while ! port_free "$ctld_port" || ! port_free $((ctld_port + 1)); do
    ctld_port=$((ctld_port + 2))
    ((ctld_port < 6917)) || die "no free pair of ports from 6817 to 6917"
  done
  write_conf "$ctld_port" $((ctld_port + 1))
  : >"$dir/log/slurmctld.log"
  : >"$dir/log/slurmd.log"
  # -c: a clean start, no jobs recovered from an earlier cluster in DIR.
  slurmctld -c -f "$conf" || { print_logs; do_stop >/dev/null; die "slurmctld did not start"; }
  slurmd -f "$conf" -N localhost || { print_logs; do_stop >/dev/null; die "slurmd did not start"; }
  local deadline=$((SECONDS + timeout))
  until node_up; do
    if ((SECONDS >= deadline)); then
      echo "slurm_cluster: error: the node is not idle after ${timeout} s:" >&2
      SLURM_CONF=$conf timeout 10 sinfo -N -l >&2 || true
      print_logs
      do_stop >/dev/null
      exit 1
    fi
    sleep 0.2
  done
  echo "export SLURM_CONF=$conf" >"$dir/env.sh.tmp"
  mv -f -- "$dir/env.sh.tmp" "$dir/env.sh"
  say "up in $dir (slurmctld on port $ctld_port, $(nproc) CPUs)"
  echo "export SLURM_CONF=$conf"
}

case "$action" in
  start) do_start ;;
  stop) do_stop ;;
  status) do_status ;;
esac
