#!/usr/bin/env bash
# A single-node Slurm on this machine, for `lnt-sim sweep --backend slurm` and its tests:
#   scripts/slurm-local.sh start|stop|status [DIR]      (DIR default /tmp/lnt-slurm)
# start writes DIR/slurm.conf (this host, its CPUs, a partition `debug`, ports of DIR's own),
# starts munged (unless one runs), slurmctld and slurmd, and waits until `sinfo` shows the node
# idle; then `export SLURM_CONF=DIR/slurm.conf` points sbatch at it. stop ends what start started, by the
# pid files (never by name). Installs nothing: scripts/setup.sh installs slurm-wlm and munge.
# start exits 77 when Slurm cannot run here (not root, a daemon missing), after writing why to
# DIR/unavailable, so that the tests skip saying why; 1 when it could run and did not start.
set -euo pipefail
action=${1:-}
dir=${2:-/tmp/lnt-slurm}
conf=$dir/slurm.conf
munge_pid=/run/munge/munged.pid

usage() {
    echo "usage: $0 start|stop|status [DIR]" >&2
    exit 2
}

alive() { [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Why Slurm cannot run here, or nothing.
unavailable_reason() {
    [[ $(id -u) -eq 0 ]] || { echo "not root (slurmd and munged run as root or munge here)"; return; }
    local b
    for b in /usr/sbin/munged /usr/sbin/slurmctld /usr/sbin/slurmd /usr/bin/sbatch /usr/bin/sinfo; do
        [[ -x $b ]] || { echo "$b is not installed (scripts/setup.sh installs slurm-wlm and munge)"; return; }
    done
}

node_idle() { SLURM_CONF=$conf sinfo -h -o %T 2>/dev/null | grep -qx idle; }

start_munge() {
    if alive "$munge_pid"; then return; fi
    if [[ ! -s /etc/munge/munge.key ]]; then
        mkdir -p /etc/munge
        head -c 1024 /dev/urandom >/etc/munge/munge.key
        chown munge:munge /etc/munge/munge.key
        chmod 0400 /etc/munge/munge.key
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    su -s /bin/sh munge -c /usr/sbin/munged
    touch "$dir/munged.started" # so that stop ends it, and only then
    local i
    for i in $(seq 1 20); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return
        sleep 0.25
    done
    echo "slurm-local: munged does not answer (munge -n | unmunge fails)" >&2
    exit 1
}

write_conf() {
    local host cpus mem port
    host=$(hostname)
    # Ports of DIR's own (from its name), so that two such clusters (two build trees' tests)
    # can run side by side.
    port=$((20000 + $(printf %s "$dir" | cksum | cut -d' ' -f1) % 10000 * 2))
    cpus=$(nproc)
    # Half the free memory: slurmd refuses a node that claims more than it has.
    mem=$(awk '/MemAvailable/ {print int($2 / 1024 / 2)}' /proc/meminfo)
    mkdir -p "$dir/state" "$dir/spool"
    cat >"$conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster on $host.
ClusterName=lnt-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    mkdir -p "$dir"
    rm -f "$dir/unavailable"
    local why
    why=$(unavailable_reason)
    if [[ -n $why ]]; then
        echo "$why" >"$dir/unavailable"
        echo "slurm-local: cannot run Slurm here: $why" >&2
        exit 77
    fi
    if alive "$dir/slurmctld.pid" && alive "$dir/slurmd.pid" && node_idle; then
        echo "slurm-local: already running (SLURM_CONF=$conf)"
        return
    fi
    start_munge
    write_conf
    alive "$dir/slurmctld.pid" || /usr/sbin/slurmctld -f "$conf"
    alive "$dir/slurmd.pid" || /usr/sbin/slurmd -f "$conf"
    local i
    for i in $(seq 1 60); do
        if node_idle; then
            echo "slurm-local: node $(hostname) idle (SLURM_CONF=$conf)"
            return
        fi
        sleep 0.5
    done
    echo "slurm-local: the node is not idle after 30 s (logs: $dir/slurmctld.log, $dir/slurmd.log):" >&2
    SLURM_CONF=$conf sinfo >&2 || true
    exit 1
}

stop_pid() {
    local file=$1 i
    alive "$file" || { rm -f "$file"; return; }
    local pid
    pid=$(cat "$file")
    kill "$pid"
    for i in $(seq 1 50); do
        kill -0 "$pid" 2>/dev/null || { rm -f "$file"; return; }
        sleep 0.2
    done
    kill -KILL "$pid" 2>/dev/null || true
    rm -f "$file"
}

stop() {
    stop_pid "$dir/slurmd.pid"
    stop_pid "$dir/slurmctld.pid"
    if [[ -e $dir/munged.started ]]; then
        stop_pid "$munge_pid"
        rm -f "$dir/munged.started"
    fi
    echo "slurm-local: stopped"
}

status() {
    local what file
    for what in slurmctld slurmd; do
        file=$dir/$what.pid
        if alive "$file"; then echo "$what: running (pid $(cat "$file"))"; else echo "$what: not running"; fi
    done
    if alive "$munge_pid"; then echo "munged: running (pid $(cat "$munge_pid"))"; else echo "munged: not running"; fi
    if [[ -e $conf ]] && node_idle; then
        echo "node: idle (SLURM_CONF=$conf)"
    else
        echo "node: not idle"
        return 1
    fi
}

case $action in
start) start ;;
stop) stop ;;
status) status ;;
*) usage ;;
esac
