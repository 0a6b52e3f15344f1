#!/usr/bin/env bash
# A one-node SLURM on this machine, for the --slurm test and for trying `scripts/sweep --slurm`
# without a cluster: munged, slurmctld and slurmd started as root, on node `localhost`, listening
# on 127.0.0.1 only (CommunicationParameters=NoCtldInAddrAny,NoInAddrAny; munged on a socket),
# with their configuration, key, state, spool, logs and sockets all in DIR (nothing in /etc or
# /var). Needs Debian's slurm-wlm and munge (.ci/run installs them).
#
#   scripts/slurm_one_node.sh up DIR     # starts it; prints `export SLURM_CONF=DIR/slurm.conf`
#   scripts/slurm_one_node.sh down DIR   # cancels every job, stops the three daemons
set -euo pipefail
action="${1:?usage: $0 up|down DIR}"
dir="$(realpath -m "${2:?usage: $0 up|down DIR}")"
conf="$dir/slurm.conf"
export PATH="$PATH:/usr/sbin:/sbin"  # the daemons, for a PATH without the sbin folders

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

stop_pid() {  # stop_pid FILE: TERM, then KILL after 10 s
    [ -f "$1" ] || return 0
    local pid; pid="$(cat "$1")"
    kill "$pid" 2>/dev/null || return 0
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
}

case "$action" in
up)
    for tool in munged slurmctld slurmd sbatch squeue scancel; do
        command -v "$tool" >/dev/null || { echo "$0: $tool not found (apt-get install slurm-wlm munge)" >&2; exit 3; }
    done
    mkdir -p "$dir"/{state,spool,log,munge}
    chmod 700 "$dir" "$dir/munge"
    key="$dir/munge/munge.key"
    head -c 1024 /dev/urandom > "$key"
    chmod 400 "$key"
    munged --force --socket="$dir/munge/munge.socket" --key-file="$key" \
        --log-file="$dir/log/munged.log" --pid-file="$dir/munge/munged.pid" \
        --seed-file="$dir/munge/munged.seed"
    host=localhost  # resolves to 127.0.0.1 whatever this machine is called
    mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
    cat > "$conf" <<EOF
# one-node SLURM written by scripts/slurm_one_node.sh; everything lives in $dir
ClusterName=tsfuzzy-one-node
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
# bind to the address the host name resolves to (127.0.0.1 here), not to every interface
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=5
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$(nproc) RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF="$conf"
    slurmctld -f "$conf"
    slurmd -f "$conf" -N "$host"
    for _ in $(seq 150); do  # up to 15 s for the node to be idle
        if sinfo -h -N -o '%T' 2>/dev/null | grep -q '^idle'; then
            echo "export SLURM_CONF=$conf"
            exit 0
        fi
        sleep 0.1
    done
    echo "$0: the one-node SLURM did not come up; logs in $dir/log" >&2
    tail -n 20 "$dir"/log/*.log >&2 || true
    exit 1
    ;;
down)
    export SLURM_CONF="$conf"
    if [ -f "$conf" ]; then scancel --full --quiet --user="$(id -un)" 2>/dev/null || true; fi
    stop_pid "$dir/slurmd.pid"
    stop_pid "$dir/slurmctld.pid"
    stop_pid "$dir/munge/munged.pid"
    ;;
*)
    echo "usage: $0 up|down DIR" >&2
    exit 2
    ;;
esac
