#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (Debian's slurm-wlm and munge), for the campaign
# test: `cluster.sh start` installs the packages where missing, writes /etc/slurm/slurm.conf
# for this host, starts munged, slurmctld and slurmd and waits until the node is idle;
# `cluster.sh stop` stops them. Needs root (or sudo).
set -euo pipefail

as_root=""
if [ "$(id -u)" != "0" ]; then as_root="sudo"; fi

start() {
    if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
        echo "installing Debian's slurm-wlm and munge"
        $as_root apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $as_root apt-get install -y -qq slurm-wlm munge >/dev/null
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        $as_root mungekey --create --force
        $as_root chown munge:munge /etc/munge/munge.key
        $as_root chmod 600 /etc/munge/munge.key
    fi
    $as_root mkdir -p /run/munge /var/log/munge /var/lib/munge
    $as_root chown munge:munge /run/munge /var/log/munge /var/lib/munge
    if ! pgrep -x munged >/dev/null; then
        $as_root runuser -u munge -- /usr/sbin/munged
    fi
    munge -n | unmunge >/dev/null

    local host cpus memory
    host="$(hostname -s)"
    cpus="$(nproc)"
    memory="$(( $(awk '/MemTotal/ { print $2 }' /proc/meminfo) / 1024 / 2 ))"
    $as_root mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
    $as_root tee /etc/slurm/slurm.conf >/dev/null <<CONF
ClusterName=centrode-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    if ! pgrep -x slurmctld >/dev/null; then $as_root slurmctld; fi
    if ! pgrep -x slurmd >/dev/null; then $as_root slurmd; fi
    for _ in $(seq 1 60); do
        if sinfo -h -o '%T' 2>/dev/null | grep -qx 'idle'; then
            echo "slurm: node $host idle ($cpus CPUs)"
            return 0
        fi
        sleep 1
    done
    echo "slurm: the node did not become idle; sinfo says:" >&2
    sinfo >&2 || true
    tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
    return 1
}

stop() {
    $as_root pkill -x slurmd || true
    $as_root pkill -x slurmctld || true
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
