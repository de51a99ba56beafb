#!/usr/bin/env bash
# A single-node Slurm on localhost for tests: Debian's slurmctld, slurmd, slurm-client and munge,
# run as root without systemd. See tools/slurm/README.md.
#
#   local-cluster.sh start    install if missing, write the config, start munged/slurmctld/slurmd,
#                             wait until the node is idle (idempotent: a running cluster is kept)
#   local-cluster.sh stop     stop the daemons this script started, by their pids (idempotent)
#   local-cluster.sh status   say what runs; exit 0 when the cluster is up, 1 otherwise
#   local-cluster.sh env      print `export SLURM_CONF=...` for `eval`
#
# State (config, logs, pids, spool) lives in $HUNTING_SLURM_DIR, default /tmp/hunting-slurm.
# Slurm commands find the config through SLURM_CONF=$HUNTING_SLURM_DIR/slurm.conf; nothing is
# written under /etc except the munge key when the munge package did not create one.
set -euo pipefail

DIR="${HUNTING_SLURM_DIR:-/tmp/hunting-slurm}"
CONF="$DIR/slurm.conf"
PIDS="$DIR/pids"
LOGS="$DIR/log"
MUNGE_KEY=/etc/munge/munge.key
MUNGE_RUN=/run/munge
START_WAIT_S="${HUNTING_SLURM_START_WAIT_S:-30}"
export SLURM_CONF="$CONF"

say() { echo "local-cluster: $*" >&2; }
die() {
    say "error: $*"
    exit 1
}

need_root() { [[ $(id -u) -eq 0 ]] || die "must run as root (it installs packages and starts daemons)"; }

# The pid recorded for daemon $1 when that process still runs, else nothing.
live_pid() {
    local f="$PIDS/$1.pid" pid
    [[ -s $f ]] || return 1
    pid=$(<"$f")
    [[ $pid =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null && echo "$pid"
}

install_packages() {
    local missing=()
    command -v munged >/dev/null || missing+=(munge)
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    [[ ${#missing[@]} -eq 0 ]] && return 0
    say "installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >"$LOGS/apt.log" 2>&1 || { tail -n 20 "$LOGS/apt.log" >&2; die "apt-get update failed"; }
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >>"$LOGS/apt.log" 2>&1 ||
        { tail -n 20 "$LOGS/apt.log" >&2; die "apt-get install ${missing[*]} failed"; }
}

# On this kind of machine /dev/null was once found replaced by a plain root-owned file (0644),
# after which munged (running as the munge user) fails with 'Failed to open "/dev/null"'.
repair_dev_null() {
    [[ -c /dev/null ]] && return 0
    say "/dev/null is not a character device; recreating it"
    rm -f /dev/null
    mknod -m 0666 /dev/null c 1 3
}

# munged refuses to start unless its key and /run/munge exist and belong to the munge user.
prepare_munge() {
    if [[ ! -s $MUNGE_KEY ]]; then
        say "creating $MUNGE_KEY"
        install -d -m 0700 -o munge -g munge /etc/munge
        dd if=/dev/urandom of="$MUNGE_KEY" bs=1 count=1024 status=none
    fi
    chown munge:munge "$MUNGE_KEY"
    chmod 0400 "$MUNGE_KEY"
    install -d -m 0755 -o munge -g munge "$MUNGE_RUN"
    install -d -m 0700 -o munge -g munge /var/log/munge /var/lib/munge
}

munge_works() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munged() {
    if munge_works; then
        say "munged already answers"
        return 0
    fi
    repair_dev_null
    prepare_munge
    spawn munged "$LOGS/munged.out" \
        setpriv --reuid=munge --regid=munge --init-groups munged -F --log-file=/var/log/munge/munged.log
    wait_for "munged answers" 10 munge_works || die "munged does not answer"
}

# slurm.conf for one node whose hardware line is copied from `slurmd -C` (a node whose declared
# CPUs or memory exceed what slurmd finds is drained with "Low RealMemory"/"Low socket*core").
write_conf() {
    local host node name
    host=$(hostname -s)
    node=$(slurmd -C | head -n 1)
    [[ $node == NodeName=* ]] || die "unexpected 'slurmd -C' output: $node"
    name=${node%% *}
    name=${name#NodeName=}
    cat >"$CONF" <<EOF
# Written by tools/slurm/local-cluster.sh: a single-node test cluster. Do not edit.
ClusterName=hunting-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
# A requeued job waits cred_expire+1 s before it may start again (default 120 s).
AuthInfo=cred_expire=5
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$LOGS/slurmctld.log
SlurmdLogFile=$LOGS/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No systemd, no cgroups: track processes through /proc, bind nothing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
MailProg=/bin/true
# No accounting (no slurmdbd, so no sacct): job state comes from scontrol/squeue.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# One task per core.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Test pending jobs every second (main loop default 60 s, backfill 30 s): otherwise a requeued
# task, eligible only after cred_expire, waits up to 30 s for the backfill pass.
SchedulerParameters=sched_interval=1,bf_interval=1,batch_sched_delay=0
# Finished jobs stay visible to scontrol for MinJobAge s (default 300). Without accounting this is
# the only record of a finished task, and scontrol requeue of a cancelled task needs it.
MinJobAge=60
KillWait=2
InactiveLimit=0
SlurmctldTimeout=10
SlurmdTimeout=10
ReturnToService=2
$node State=UNKNOWN
PartitionName=debug Nodes=$name Default=YES MaxTime=INFINITE State=UP
EOF
    sed -i 's/^NodeName=\([^ ]*\)/NodeName=\1 NodeAddr=127.0.0.1/' "$CONF"
}

# spawn NAME LOG CMD...: run CMD in the foreground mode of the daemon, detached into its own
# session, and record its pid (the daemons' own pid files proved unreliable here: slurmd's named
# a pid that did not exist).
spawn() {
    local name=$1 log=$2
    shift 2
    setsid "$@" >>"$log" 2>&1 </dev/null &
    echo $! >"$PIDS/$name.pid"
}

# wait_for WHAT SECONDS CMD...: poll CMD every 0.2 s for at most SECONDS of wall time; fail early
# when a daemon this script started has exited.
wait_for() {
    local what=$1 limit=$2 end name
    shift 2
    end=$((SECONDS + limit))
    while ! "$@"; do
        for name in munged slurmctld slurmd; do
            if [[ -s $PIDS/$name.pid ]] && ! live_pid "$name" >/dev/null; then
                say "$name (pid $(<"$PIDS/$name.pid")) exited while waiting until $what"
                return 1
            fi
        done
        if ((SECONDS >= end)); then
            say "gave up after ${limit}s waiting until $what"
            return 1
        fi
        sleep 0.2
    done
}

node_state() { timeout 3 sinfo -h -N -o '%T' 2>/dev/null | head -n 1; }
node_idle() { [[ $(node_state) == idle* ]]; }

show_logs() {
    local f
    for f in "$LOGS"/slurmctld.log "$LOGS"/slurmd.log /var/log/munge/munged.log; do
        [[ -f $f ]] && { echo "---- tail of $f" >&2; tail -n 20 "$f" >&2; }
    done
    sinfo -N -l >&2 2>&1 || true
}

start_daemon() {
    local name=$1
    shift
    if live_pid "$name" >/dev/null; then
        say "$name already runs (pid $(live_pid "$name"))"
        return 0
    fi
    spawn "$name" "$LOGS/$name.out" "$@"
}

cmd_start() {
    need_root
    if [[ -f $CONF ]] && live_pid slurmctld >/dev/null && live_pid slurmd >/dev/null && node_idle; then
        say "already up ($CONF)"
        return 0
    fi
    mkdir -p "$DIR" "$PIDS" "$LOGS" "$DIR/state" "$DIR/spool"
    install_packages
    start_munged
    write_conf
    start_daemon slurmctld slurmctld -D -f "$CONF"
    start_daemon slurmd slurmd -D -f "$CONF"
    wait_for "sinfo shows the node idle" "$START_WAIT_S" node_idle || { show_logs; die "node is '$(node_state)', not idle"; }
    say "up: node $(sinfo -h -N -o '%N %T %c'), SLURM_CONF=$CONF"
}

stop_pid() {
    local name=$1 pid
    pid=$(live_pid "$name") || { rm -f "$PIDS/$name.pid"; return 0; }
    kill "$pid"
    local t=0
    while kill -0 "$pid" 2>/dev/null && ((t < 50)); do
        sleep 0.2
        t=$((t + 1))
    done
    if kill -0 "$pid" 2>/dev/null; then
        say "$name (pid $pid) ignored SIGTERM; sending SIGKILL"
        kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$PIDS/$name.pid"
    say "stopped $name (pid $pid)"
}

cmd_stop() {
    [[ -d $DIR ]] || { say "nothing to stop ($DIR absent)"; return 0; }
    # Jobs still running would be orphaned by slurmd's exit under proctrack/linuxproc.
    if live_pid slurmctld >/dev/null; then
        scancel --full --quiet --user=root 2>/dev/null || true
    fi
    stop_pid slurmd
    stop_pid slurmctld
    stop_pid munged
    rm -rf "$DIR/state" "$DIR/spool"
}

cmd_status() {
    local up=0 name pid
    for name in munged slurmctld slurmd; do
        if pid=$(live_pid "$name"); then
            echo "$name: running (pid $pid)"
        else
            echo "$name: not running (as started by this script)"
            [[ $name == munged ]] && munge_works && echo "munged: another munged answers" && continue
            up=1
        fi
    done
    if ((up == 0)); then
        echo "node: $(sinfo -h -N -o '%N %T cpus=%c' 2>/dev/null || echo unreachable)"
        echo "SLURM_CONF=$CONF"
    fi
    return "$up"
}

case "${1:-}" in
start) cmd_start ;;
stop) cmd_stop ;;
status) cmd_status ;;
env) echo "export SLURM_CONF=$CONF" ;;
*)
    echo "usage: $0 start|stop|status|env   (state in \$HUNTING_SLURM_DIR, default /tmp/hunting-slurm)" >&2
    exit 2
    ;;
esac
