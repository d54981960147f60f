#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on localhost, for trying `slosh submit` and for
# the CI check. Runs as root on a machine without systemd (Debian/Ubuntu packages).
#
#   local-slurm.sh start    install slurm-wlm + munge if missing, start munged, slurmctld
#                           and slurmd in the background, wait until the node is idle
#   local-slurm.sh stop     stop them (by recorded process id: slurmd, slurmctld, munged)
#   local-slurm.sh status   show the daemons, sinfo and squeue
#   local-slurm.sh env      print the `export SLURM_CONF=...` line for eval
#
# State, configuration, logs and process ids live in $SLURM_LOCAL_DIR
# (default /tmp/slosh-slurm). The configuration is $SLURM_LOCAL_DIR/slurm.conf, so
# every Slurm command needs SLURM_CONF pointing there:
#   eval "$(deploy/slurm/local-slurm.sh env)"
set -euo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/slosh-slurm}
CONF=$DIR/slurm.conf
START_TIMEOUT=${SLURM_LOCAL_START_TIMEOUT:-60}
export SLURM_CONF=$CONF

log() { echo "local-slurm: $*" >&2; }

alive() { # pid -> 0 if running (zombies count as exited)
    local pid=$1 state
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 1
    state=$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null || echo X)
    [ "$state" != Z ] && [ "$state" != X ]
}

pid_of() { cat "$DIR/$1.pid" 2>/dev/null || true; }

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v munged >/dev/null && command -v sbatch >/dev/null; then
        return
    fi
    log "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
}

print_logs() {
    local f
    for f in "$DIR"/log/*.log; do
        [ -e "$f" ] || continue
        echo "----- $f (last 80 lines) -----" >&2
        tail -n 80 "$f" >&2 || true
    done
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        log "munged already running; using it"
        return
    fi
    mkdir -p /run/munge /var/lib/munge /var/log/munge /etc/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge /etc/munge
    chmod 0755 /run/munge
    chmod 0700 /etc/munge
    if [ ! -s /etc/munge/munge.key ]; then
        log "creating /etc/munge/munge.key"
        mungekey --create --keyfile=/etc/munge/munge.key
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 0400 /etc/munge/munge.key
    # setpriv execs munged, so $! is munged's own process id.
    setpriv --reuid=munge --regid=munge --init-groups \
        /usr/sbin/munged -F </dev/null >>"$DIR/log/munged.log" 2>&1 &
    echo $! >"$DIR/munged.pid"
    local i
    for i in $(seq 50); do
        if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then return; fi
        alive "$(pid_of munged)" || break
        sleep 0.1
    done
    log "munged did not come up"
    return 1
}

write_conf() {
    local cpus mem
    cpus=$(slurmd -C | sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' | head -n1)
    mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n1)
    : "${cpus:=1}" "${mem:=1000}"
    cat >"$CONF" <<EOF
# Written by local-slurm.sh: a single-node cluster on localhost.
ClusterName=slosh-local
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=${SLURM_LOCAL_CTLD_PORT:-6817}
SlurmdPort=${SLURM_LOCAL_SLURMD_PORT:-6818}
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pidfile
SlurmdPidFile=$DIR/slurmd.pidfile
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SchedulerParameters=batch_sched_delay=0,sched_min_interval=100000
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

node_state() { sinfo -h -N -o '%T' 2>/dev/null | head -n1 || true; }

cmd_start() {
    [ "$(id -u)" = 0 ] || { log "must run as root"; exit 1; }
    if alive "$(pid_of slurmctld)" || alive "$(pid_of slurmd)"; then
        log "already running (use stop first)"
        exit 1
    fi
    install_packages
    local t0=$SECONDS
    rm -rf "$DIR/state" "$DIR/spool"
    mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
    write_conf
    start_munge || { print_logs; cmd_stop || true; exit 1; }
    slurmctld -D -f "$CONF" </dev/null >>"$DIR/log/slurmctld.stderr.log" 2>&1 &
    echo $! >"$DIR/slurmctld.pid"
    slurmd -D -N localhost -f "$CONF" </dev/null >>"$DIR/log/slurmd.stderr.log" 2>&1 &
    echo $! >"$DIR/slurmd.pid"
    local state=
    while [ $((SECONDS - t0)) -lt "$START_TIMEOUT" ]; do
        state=$(node_state)
        case $state in idle*) break ;; esac
        if ! alive "$(pid_of slurmctld)" || ! alive "$(pid_of slurmd)"; then
            log "a daemon exited during start"
            break
        fi
        sleep 0.5
    done
    case $state in
    idle*) ;;
    *)
        log "node not idle after $((SECONDS - t0)) s (state: '${state:-none}')"
        sinfo -N -l >&2 || true
        print_logs
        cmd_stop || true
        exit 1
        ;;
    esac
    log "up in $((SECONDS - t0)) s: node localhost idle; logs in $DIR/log"
    echo "export SLURM_CONF=$CONF"
}

stop_one() { # name
    local name=$1 pid i
    pid=$(pid_of "$name")
    [ -n "$pid" ] || return 0
    if alive "$pid"; then
        kill -TERM "$pid" 2>/dev/null || true
        for i in $(seq 150); do
            alive "$pid" || break
            sleep 0.1
        done
        if alive "$pid"; then
            log "$name ($pid) did not stop after 15 s; killing it"
            kill -KILL "$pid" 2>/dev/null || true
            for i in $(seq 50); do
                alive "$pid" || break
                sleep 0.1
            done
        fi
    fi
    rm -f "$DIR/$name.pid"
}

cmd_stop() {
    # slurmd first: stopping slurmctld first makes slurmd wait for it.
    stop_one slurmd
    stop_one slurmctld
    stop_one munged
    log "stopped"
}

cmd_status() {
    local name pid rc=0
    for name in munged slurmctld slurmd; do
        pid=$(pid_of "$name")
        if alive "$pid"; then echo "$name: running (pid $pid)"; else echo "$name: not running"; rc=1; fi
    done
    sinfo -N -l || rc=1
    squeue || rc=1
    return $rc
}

case ${1:-} in
start) cmd_start ;;
stop) cmd_stop ;;
status) cmd_status ;;
env) echo "export SLURM_CONF=$CONF" ;;
*)
    echo "usage: $0 start|stop|status|env" >&2
    exit 2
    ;;
esac
