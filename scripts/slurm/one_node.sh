#!/usr/bin/env bash
# A throw-away one-node Slurm cluster on this machine (slurmctld + slurmd + a private
# munged), for trying the batch scripts and for the array test (test_array.sh). No
# systemd needed: the daemons are started and stopped by their pid files.
#
#   scripts/slurm/one_node.sh start   install slurm-wlm + munge with apt-get if missing,
#                                     start the daemons, wait for the node; prints the env
#   scripts/slurm/one_node.sh stop    cancel the jobs, stop the daemons; keeps the state
#   scripts/slurm/one_node.sh env     print `export SLURM_CONF=…` for sbatch/squeue
#   scripts/slurm/one_node.sh status  exit 0 when all three daemons run
#
# Everything lives in $FLIPFLOW_SLURM_DIR (default ${TMPDIR:-/tmp}/flipflow-slurm):
# configuration, munge key and socket, spool, state, logs, pid files; nothing goes to
# /etc except through apt-get. Needs root (slurmd runs the jobs as their submitter and
# SlurmUser is root here). Ports: $FLIPFLOW_SLURM_PORT and the next one (6817, 6818)
# on 127.0.0.1.
set -euo pipefail

ROOT=${FLIPFLOW_SLURM_DIR:-${TMPDIR:-/tmp}/flipflow-slurm}
PORT=${FLIPFLOW_SLURM_PORT:-6817}
CONF=$ROOT/etc/slurm.conf
MUNGE=$ROOT/munge
SOCKET=$MUNGE/run/munge.socket
PATH=$PATH:/usr/sbin:/sbin
export SLURM_CONF=$CONF

say() { echo "one_node: $*" >&2; }
fail() { say "error: $*"; exit 1; }

# alive PIDFILE NAME: print the pid when the file names a live process called NAME.
alive() {
    local pid
    [ -r "$1" ] || return 1
    pid=$(tr -cd '0-9' <"$1")
    [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ] || return 1
    echo "$pid"
}

# await SECONDS COMMAND…: poll every 0.1 s until COMMAND succeeds.
await() {
    local n=$(($1 * 10)); shift
    while ! "$@" >/dev/null 2>&1; do
        n=$((n - 1)); [ "$n" -gt 0 ] || return 1; sleep 0.1
    done
}

# halt PIDFILE NAME: SIGTERM, then SIGKILL after 15 s.
halt() {
    local pid
    pid=$(alive "$1" "$2") || return 0
    kill -TERM "$pid" 2>/dev/null || true
    if ! await 15 test ! -e "/proc/$pid"; then
        say "$2 ignored SIGTERM; killing it"; kill -KILL "$pid" 2>/dev/null || true
    fi
    say "stopped $2"
}

install_if_missing() {
    local b missing=0
    for b in slurmctld slurmd munged sbatch; do command -v "$b" >/dev/null || missing=1; done
    [ "$missing" = 0 ] && return 0
    [ "$(id -u)" = 0 ] || fail "slurm-wlm and munge are not installed (apt-get needs root)"
    say "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null
}

start_munge() {
    # munged wants its key, log and seed private but the socket's folder searchable.
    mkdir -p "$MUNGE"/{etc,log,lib,run}
    chmod 700 "$MUNGE"/etc "$MUNGE"/log "$MUNGE"/lib
    chmod 755 "$ROOT" "$MUNGE" "$MUNGE"/run
    if [ ! -s "$MUNGE/etc/munge.key" ]; then
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile="$MUNGE/etc/munge.key"
        else
            head -c 1024 /dev/urandom >"$MUNGE/etc/munge.key"
        fi
        chmod 600 "$MUNGE/etc/munge.key"
    fi
    alive "$MUNGE/run/munged.pid" munged >/dev/null && return 0
    rm -f "$SOCKET" "$SOCKET.lock"
    munged --socket="$SOCKET" --key-file="$MUNGE/etc/munge.key" \
        --pid-file="$MUNGE/run/munged.pid" --log-file="$MUNGE/log/munged.log" \
        --seed-file="$MUNGE/lib/munged.seed" || fail "munged did not start; see $MUNGE/log"
    await 5 test -S "$SOCKET" || fail "no munge socket at $SOCKET"
    munge -n -S "$SOCKET" | unmunge -S "$SOCKET" >/dev/null || fail "munge cannot decode its own credential"
}

write_conf() {
    local host mem
    host=$(hostname -s)
    # slurmd drains a node that reports less memory than configured: leave a margin.
    mem=$(awk '/^MemTotal:/ { print int($2 / 1024) }' /proc/meminfo)
    mem=$((mem > 2048 ? mem - 1024 : mem / 2))
    mkdir -p "$ROOT"/{etc,run,log,state,spool}
    # No cgroup plugins (they need a writable cgroup tree), no accounting.
    cat >"$CONF" <<CONF
ClusterName=flipflow
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$ROOT/state
SlurmdSpoolDir=$ROOT/spool
SlurmctldPidFile=$ROOT/run/slurmctld.pid
SlurmdPidFile=$ROOT/run/slurmd.pid
SlurmctldLogFile=$ROOT/log/slurmctld.log
SlurmdLogFile=$ROOT/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
}

node_up() {
    case $(sinfo -h -N -o %t 2>/dev/null | head -1) in
        idle | mix | mixed | alloc | allocated) return 0 ;;
        *) return 1 ;;
    esac
}

start() {
    [ "$(id -u)" = 0 ] || fail "run as root (SlurmUser is root)"
    install_if_missing
    mkdir -p "$ROOT"
    start_munge
    if ! alive "$ROOT/run/slurmctld.pid" slurmctld >/dev/null; then
        write_conf
        # -c: forget saved jobs. After an unclean stop the state lists jobs as running
        # that nothing runs any more, and they would hold the CPUs.
        slurmctld -f "$CONF" -c || fail "slurmctld did not start; see $ROOT/log"
        await 10 alive "$ROOT/run/slurmctld.pid" slurmctld || true
    fi
    if ! alive "$ROOT/run/slurmd.pid" slurmd >/dev/null; then
        slurmd -f "$CONF" -N "$(hostname -s)" || fail "slurmd did not start; see $ROOT/log"
        await 10 alive "$ROOT/run/slurmd.pid" slurmd || true
    fi
    await "${FLIPFLOW_SLURM_START_TIMEOUT:-60}" node_up || fail "the node is not up; see $ROOT/log"
    say "node $(hostname -s) up; state in $ROOT"
    echo "export SLURM_CONF=$CONF"
}

# The job steps of our slurmd (they run in our spool folder).
our_steps() {
    local pid
    for pid in $(ps -eo pid=,comm= | awk '$2 == "slurmstepd" { print $1 }'); do
        case $(readlink "/proc/$pid/cwd" 2>/dev/null) in "$ROOT"/*) echo "$pid" ;; esac
    done
}

# The processes below PID, children first.
tree() {
    local c
    for c in $(ps -eo pid=,ppid= | awk -v p="$1" '$2 == p { print $1 }'); do tree "$c"; echo "$c"; done
}

stop() {
    if alive "$ROOT/run/slurmctld.pid" slurmctld >/dev/null; then
        squeue -h -o %A 2>/dev/null | xargs -r scancel 2>/dev/null || true
        # A job that catches SIGTERM gets KillWait (30 s) before SIGKILL.
        await 45 test -z "$(squeue -h 2>/dev/null)" || say "jobs still queued"
    fi
    halt "$ROOT/run/slurmd.pid" slurmd
    # A step that outlived slurmd: it ignores SIGTERM, so end its processes, then it.
    local s kids
    for s in $(our_steps); do
        kids=$(tree "$s")
        # shellcheck disable=SC2086
        [ -z "$kids" ] || kill -KILL $kids 2>/dev/null || true
        kill -KILL "$s" 2>/dev/null || true
    done
    halt "$ROOT/run/slurmctld.pid" slurmctld
    halt "$MUNGE/run/munged.pid" munged
}

status() {
    local up=0 d
    for d in slurmctld slurmd; do
        alive "$ROOT/run/$d.pid" "$d" >/dev/null && up=$((up + 1))
    done
    alive "$MUNGE/run/munged.pid" munged >/dev/null && up=$((up + 1))
    echo "$up of 3 daemons running; SLURM_CONF=$CONF"
    [ "$up" = 3 ]
}

case ${1:-} in
    start) start ;;
    stop) stop ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    status) status ;;
    *) echo "usage: $0 start|stop|env|status" >&2; exit 2 ;;
esac
