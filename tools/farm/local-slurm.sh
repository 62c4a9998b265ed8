#!/usr/bin/env bash
# local-slurm.sh: a private one-node Slurm cluster on loopback, for tests and for
# trying `hamilton farm slurm` on one machine. Needs root and the Debian packages
# slurmctld, slurmd, slurm-client and munge; no systemd, no cgroups, nothing in /etc.
#
#   tools/farm/local-slurm.sh start DIR   # prints `export SLURM_CONF=DIR/etc/slurm.conf`
#   tools/farm/local-slurm.sh stop DIR    # stops exactly the daemons `start` started
#   tools/farm/local-slurm.sh status DIR  # exit 0 when all three daemons run
#
#   eval "$(tools/farm/local-slurm.sh start /tmp/slurm)"; sbatch --wrap hostname
#
# Everything lives under DIR: the munge key and socket (munged runs as user `munge`
# with its own socket, so a system munged is neither needed nor disturbed),
# slurm.conf, state, spool, logs, the job-completion log (DIR/log/jobcomp.txt) and
# the daemons' PIDs (DIR/pids/*.pid). The node is named `localhost`, its CPUs and
# memory come from `slurmd -C`; the ports are the first free pair from 6817/6818 on.
# Facts this relies on (measured on Debian 12, Slurm 22.05):
# - munged refuses a key that is group-readable and a socket directory it does not own;
# - proctrack/linuxproc and task/none need no cgroups;
# - batch_sched_delay=0 starts array tasks in about a second instead of three;
# - daemons must be detached (setsid, stdin from /dev/null, output to files) or the
#   caller's output pipe never closes.
set -euo pipefail

usage() { echo "usage: $0 start|stop|status DIR" >&2; exit 2; }
[[ $# -eq 2 ]] || usage
action=$1
dir=$2

die() { echo "local-slurm: $*" >&2; exit 1; }

port_in_use() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

# True when the PID in file $1 is alive and runs program $2.
pid_alive() {
    local file=$1 name=$2 pid
    [[ -f $file ]] || return 1
    pid=$(<"$file")
    [[ -n $pid && -r /proc/$pid/comm ]] || return 1
    [[ $(</proc/"$pid"/comm) == "$name" ]]
}

# Starts "$@" detached as its own session; writes its PID to $1.
start_detached() {
    local pidfile=$1 log=$2
    shift 2
    setsid "$@" </dev/null >"$log" 2>&1 &
    echo $! >"$pidfile"
}

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
    local deadline=$((SECONDS + $1)) what=$2
    shift 2
    until "$@" >/dev/null 2>&1; do
        ((SECONDS < deadline)) || return 1
        sleep 0.2
    done
    [[ -n $what ]]
}

start() {
    [[ $(id -u) -eq 0 ]] || die "must run as root (slurmd launches jobs as their owner)"
    for prog in munged slurmctld slurmd sbatch; do
        command -v "$prog" >/dev/null || die "$prog not found (install slurmctld slurmd slurm-client munge)"
    done
    id munge >/dev/null 2>&1 || die "user 'munge' missing (install the munge package)"
    mkdir -p "$dir"
    dir=$(cd "$dir" && pwd)
    if pid_alive "$dir/pids/slurmctld.pid" slurmctld; then
        die "a cluster already runs in $dir (stop it first)"
    fi
    mkdir -p "$dir"/{etc,state,spool,log,pids,munge}
    # munged runs as `munge` and must reach its directory.
    chmod 0755 "$dir"
    chown munge:munge "$dir/munge"
    chmod 0755 "$dir/munge"   # munged wants the socket directory searchable by all
    if ! setpriv --reuid=munge --regid=munge --clear-groups test -x "$dir/munge"; then
        die "user munge cannot reach $dir/munge (a parent directory is not searchable)"
    fi
    local key=$dir/munge/munge.key
    if [[ ! -f $key ]]; then
        dd if=/dev/urandom of="$key" bs=1 count=1024 status=none
    fi
    chown munge:munge "$key"
    chmod 0400 "$key"

    local socket=$dir/munge/munge.socket
    start_detached "$dir/pids/munged.pid" "$dir/log/munged.out" \
        setpriv --reuid=munge --regid=munge --clear-groups \
        munged --foreground --socket="$socket" --key-file="$key" \
        --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
        --seed-file="$dir/munge/munged.seed"
    wait_for 10 munge test -S "$socket" || die "munged did not start (see $dir/log/munged.out, $dir/munge/munged.log)"

    local ctld_port=6817
    while port_in_use "$ctld_port" || port_in_use $((ctld_port + 1)); do
        ctld_port=$((ctld_port + 2))
        ((ctld_port < 7000)) || die "no free port pair in 6817-6999"
    done
    local node
    node=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]*/NodeName=localhost NodeAddr=127.0.0.1/')
    cat >"$dir/etc/slurm.conf" <<EOF
# Written by tools/farm/local-slurm.sh: a one-node cluster on loopback.
ClusterName=hamilton-local
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$((ctld_port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/pids/slurmctld.own.pid
SlurmdPidFile=$dir/pids/slurmd.own.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=300
$node
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF=$dir/etc/slurm.conf
    start_detached "$dir/pids/slurmctld.pid" "$dir/log/slurmctld.out" slurmctld -D -i -f "$SLURM_CONF"
    wait_for 20 slurmctld scontrol ping || die "slurmctld did not answer (see $dir/log/slurmctld.log)"
    start_detached "$dir/pids/slurmd.pid" "$dir/log/slurmd.out" slurmd -D -N localhost -f "$SLURM_CONF"
    node_idle() { [[ $(sinfo -h -n localhost -o %t 2>/dev/null) == idle ]]; }
    wait_for 30 slurmd node_idle || die "node localhost did not become idle (see $dir/log/slurmd.log)"
    echo "export SLURM_CONF=$SLURM_CONF"
}

stop() {
    [[ -d $dir/pids ]] || die "no cluster in $dir"
    local name pid
    # Cancel this cluster's jobs first, so that no job step outlives slurmd.
    if pid_alive "$dir/pids/slurmctld.pid" slurmctld && pid_alive "$dir/pids/slurmd.pid" slurmd; then
        export SLURM_CONF=$dir/etc/slurm.conf
        local jobs
        jobs=$(squeue -h -o %A 2>/dev/null || true)
        if [[ -n $jobs ]]; then
            # shellcheck disable=SC2086
            scancel $jobs 2>/dev/null || true
            local deadline=$((SECONDS + 15))
            while [[ -n $(squeue -h -t running,completing -o %A 2>/dev/null) ]] && ((SECONDS < deadline)); do
                sleep 0.2
            done
        fi
    fi
    for name in slurmd slurmctld munged; do
        local file=$dir/pids/$name.pid
        [[ -f $file ]] || continue
        pid=$(<"$file")
        # munged runs under setpriv, which execs it: the PID is munged's.
        if [[ -n $pid && -r /proc/$pid/comm && $(</proc/"$pid"/comm) == "$name" ]]; then
            kill -TERM "$pid" 2>/dev/null || true
            local deadline=$((SECONDS + 15))
            while [[ -e /proc/$pid ]] && ((SECONDS < deadline)); do sleep 0.1; done
            if [[ -e /proc/$pid ]]; then kill -KILL "$pid" 2>/dev/null || true; fi
        fi
        rm -f "$file"
    done
    rm -f "$dir/pids/slurmctld.own.pid" "$dir/pids/slurmd.own.pid"
}

status() {
    local ok=0 name
    for name in munged slurmctld slurmd; do
        if pid_alive "$dir/pids/$name.pid" "$name"; then
            echo "$name running (pid $(<"$dir/pids/$name.pid"))"
        else
            echo "$name not running"
            ok=1
        fi
    done
    return $ok
}

case $action in
    start) start ;;
    stop) stop ;;
    status) status ;;
    *) usage ;;
esac
