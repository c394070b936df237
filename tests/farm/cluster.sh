#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the farm tests: munged with a key made for it, slurmctld
# and slurmd on localhost with a generated slurm.conf (one partition, random ports), everything below DIR.
#
#   tests/farm/cluster.sh start DIR   # prints nothing on success; DIR/slurm.conf is what SLURM_CONF names
#   tests/farm/cluster.sh stop DIR    # stops the three daemons (the files stay: the caller removes DIR)
#
# Exit status 77 (ctest's skip) with one line on stderr when no cluster can start here: not root (slurmd
# must start job steps as their user), or the Debian packages (slurmctld slurmd slurm-client munge) are
# missing. Any other failure exits 1 with the daemons' logs' last lines.
set -uo pipefail
action=${1:?start or stop} dir=${2:?a folder for the cluster}

skip() {
    echo "farm: skipped: $*" >&2
    exit 77
}

stop() {
    [[ -f $dir/slurm.conf ]] && SLURM_CONF=$dir/slurm.conf timeout 10 scontrol shutdown > /dev/null 2>&1
    for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/pid"; do
        [[ -f $pidfile ]] || continue
        pid=$(cat "$pidfile" 2> /dev/null)
        [[ -n $pid ]] || continue
        for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; [[ $pidfile == */munge/pid ]] && kill "$pid" 2> /dev/null; sleep 0.1; done
        kill -9 "$pid" 2> /dev/null
    done
    return 0
}

fail() {
    echo "farm: the cluster did not start: $*" >&2
    for log in "$dir"/log/*.log; do echo "== $log" >&2; tail -n 15 "$log" >&2; done
    stop
    exit 1
}

if [[ $action == stop ]]; then
    stop
    exit 0
fi
[[ $action == start ]] || { echo "usage: cluster.sh start|stop DIR" >&2; exit 2; }

[[ $(id -u) -eq 0 ]] || skip "a one-node Slurm cluster needs root (slurmd starts the tasks as their user)"
for exe in munged mungekey slurmctld slurmd sbatch squeue scontrol; do
    command -v "$exe" > /dev/null || skip "$exe is not installed (.ci/setup installs slurmctld slurmd slurm-client munge)"
done

mkdir -p "$dir"/{munge,state,spool,log} || fail "cannot create $dir"
chmod 711 "$dir/munge"
mungekey --create --keyfile="$dir/munge/munge.key" > /dev/null 2>&1 || fail "mungekey could not make a key"
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/socket" --pid-file="$dir/munge/pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" || fail "munged did not start"

node=$(hostname -s)
# Two free ports (the kernel's ephemeral range is avoided; a port in use is tried again).
port() {
    local p
    for _ in $(seq 50); do
        p=$((20000 + RANDOM % 9000))
        (echo > "/dev/tcp/127.0.0.1/$p") 2> /dev/null || { echo "$p"; return; }
    done
    echo 29999
}
ctld_port=$(port) slurmd_port=$(port)
[[ $slurmd_port == "$ctld_port" ]] && slurmd_port=$((ctld_port + 1))
cat > "$dir/slurm.conf" << EOF
ClusterName=impostor-farm-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
AuthInfo=socket=$dir/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
JobRequeue=1
MinJobAge=600
DefMemPerCPU=1024
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2)) State=UNKNOWN
PartitionName=farm Nodes=$node Default=YES MaxTime=60 State=UP
EOF
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$SLURM_CONF" || fail "slurmctld exited"
slurmd -f "$SLURM_CONF" || fail "slurmd exited"
for _ in $(seq 100); do
    [[ $(sinfo -h -o %T 2> /dev/null) == idle ]] && exit 0
    sleep 0.2
done
fail "the node is not idle after 20 s ($(sinfo -h -o %T 2>&1))"
