#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the executor's tests and for a user to try
# `tidepile run ... --executor slurm` before taking a campaign to the group's cluster (issue 33).
#
#   scripts/slurm-local-cluster.sh start    # munged, slurmctld, slurmd from Debian's packages
#   eval "$(scripts/slurm-local-cluster.sh env)"   # SLURM_CONF for sbatch, squeue, sacct, scancel
#   scripts/slurm-local-cluster.sh status
#   scripts/slurm-local-cluster.sh stop     # stops every daemon it started, by pid
#   scripts/slurm-local-cluster.sh restart-controller [SECONDS]   # the tests' controller fault
#   scripts/slurm-local-cluster.sh restart-node   # the tests' lost node (NODE_FAIL)
#
# Everything lives under $TIDEPILE_SLURM_DIR (default /tmp/tidepile-slurm): its own munge key and
# socket, slurm.conf, spool, state and logs, and its own ports (TIDEPILE_SLURM_PORT, default 6917,
# and the next one), so a system-wide Slurm (/etc/slurm, port 6817, /run/munge) is never touched.
# One node with this machine's cores and memory, select/cons_tres; ended jobs' states through
# jobcomp/filetxt and, where slurmdbd runs (TIDEPILE_SLURM_ACCOUNTING=1), through sacct.
set -euo pipefail

DIR=${TIDEPILE_SLURM_DIR:-/tmp/tidepile-slurm}
PORT=${TIDEPILE_SLURM_PORT:-6917}
NODE=$(hostname -s)
CONF=$DIR/etc/slurm.conf
DAEMONS=(slurmd slurmctld munged)  # the order they stop in

die() { echo "slurm-local-cluster: $*" >&2; exit 2; }
pid_of() { [[ -s $DIR/run/$1.pid ]] && cat "$DIR/run/$1.pid"; }
alive() { local pid; pid=$(pid_of "$1") && kill -0 "$pid" 2>/dev/null; }

write_config() {
  local cpus mem_mb
  # TIDEPILE_SLURM_CPUS: CPUs the node offers (default: the machine's); more than it has lets a
  # test's trivial jobs, which mostly wait on Slurm's own start-up, run side by side
  cpus=${TIDEPILE_SLURM_CPUS:-$(nproc)}
  # a little under the machine's memory: slurmd refuses a node that reports less than it is said to have
  mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10 ))
  mkdir -p "$DIR"/{etc,run,log,state,spool,munge}
  cat >"$CONF" <<EOF
# written by scripts/slurm-local-cluster.sh; a one-node cluster of its own
ClusterName=tidepile-local
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/munge.socket.2
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool/slurmd-%n
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
PlugStackConfig=$DIR/etc/plugstack.conf
SwitchType=switch/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=$((mem_mb / cpus))
SchedulerType=sched/backfill
ReturnToService=2
JobCompType=jobcomp/filetxt
JobCompLoc=$DIR/log/jobcomp.txt
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=2
$(memory_lines)
AccountingStorageType=accounting_storage/none
MinJobAge=300
KillWait=5
InactiveLimit=0
SlurmctldTimeout=60
SlurmdTimeout=10
MaxArraySize=10001
SlurmdParameters=config_overrides
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  : >"$DIR/etc/plugstack.conf"
  printf 'CgroupPlugin=cgroup/v1\nConstrainRAMSpace=yes\nConstrainSwapSpace=yes\n' >"$DIR/etc/cgroup.conf"
}

# How a job's --mem is enforced: by the kernel in a memory cgroup where the cgroup-v1 memory
# controller is mounted (Slurm then reports OUT_OF_MEMORY), else by Slurm polling the job's
# processes every JobAcctGatherFrequency seconds (a job over its memory is killed and FAILED, with
# "exceeded memory limit" in its output). The choice is left in $DIR/etc/memory-enforcement.
memory_enforcement() { [[ -d /sys/fs/cgroup/memory ]] && echo cgroup || echo polling; }

memory_lines() {
  if [[ $(memory_enforcement) == cgroup ]]; then
    printf 'ProctrackType=proctrack/cgroup\nTaskPlugin=task/cgroup\n'
  else
    printf 'ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherParams=OverMemoryKill\n'
  fi
}

start_munge() {
  [[ -s $DIR/munge/munge.key ]] || { dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none; }
  chmod 700 "$DIR/munge"
  chmod 400 "$DIR/munge/munge.key"
  munged --force --socket="$DIR/munge/munge.socket.2" --key-file="$DIR/munge/munge.key" \
    --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/munged.seed"
}

wait_for() {  # seconds, description, command...
  local seconds=$1 what=$2
  shift 2
  for _ in $(seq $((seconds * 5))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.2; done
  die "$what did not come up within ${seconds} s (logs: $DIR/log)"
}

node_idle() { SLURM_CONF=$CONF sinfo -h -n "$NODE" -o %t | grep -Eq '^(idle|mix|alloc)'; }
node_down() { SLURM_CONF=$CONF sinfo -h -n "$NODE" -o %t | grep -Eq '^down'; }

start() {
  command -v slurmctld >/dev/null && command -v munged >/dev/null ||
    die "slurm-wlm and munge are not installed (scripts/install-deps.sh --slurm)"
  for d in "${DAEMONS[@]}"; do alive "$d" && die "$d is already running (pid $(pid_of "$d")); stop first"; done
  write_config
  memory_enforcement >"$DIR/etc/memory-enforcement"
  mkdir -p "$DIR/spool/slurmd-$NODE"
  start_munge
  wait_for 10 munged test -S "$DIR/munge/munge.socket.2"
  slurmctld -f "$CONF"
  wait_for 20 slurmctld env SLURM_CONF="$CONF" scontrol ping
  slurmd -f "$CONF" -N "$NODE"
  wait_for 30 "the node $NODE" node_idle
  echo "slurm-local-cluster: up under $DIR (node $NODE, ${TIDEPILE_SLURM_CPUS:-$(nproc)} CPUs); export SLURM_CONF=$CONF"
}

stop_daemon() {  # name: SIGTERM by its pid file, SIGKILL after 10 s
  local pid
  pid=$(pid_of "$1") || return 0
  if kill -TERM "$pid" 2>/dev/null; then
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  fi
  rm -f "$DIR/run/$1.pid"
}

stop() {
  for d in "${DAEMONS[@]}"; do stop_daemon "$d"; done
  echo "slurm-local-cluster: stopped"
}

# The fault of a controller restarted mid-campaign: slurmctld stopped, down for SECONDS (default
# 10), started again from its saved state; the jobs on slurmd run on meanwhile.
restart_controller() {
  alive slurmctld || die "slurmctld is not running"
  stop_daemon slurmctld
  sleep "${1:-10}"
  slurmctld -f "$CONF"
  wait_for 20 slurmctld env SLURM_CONF="$CONF" scontrol ping
  echo "slurm-local-cluster: slurmctld restarted"
}

# The fault of a node lost mid-job: slurmd killed outright (its jobs' steps left behind, as on a
# node that stopped answering), started again once the controller has marked the node down (its
# running jobs NODE_FAIL; SlurmdTimeout=10 makes that 10-30 s); the leftover steps are ended then.
restart_node() {
  alive slurmd || die "slurmd is not running"
  kill -KILL "$(pid_of slurmd)"
  rm -f "$DIR/run/slurmd.pid"
  wait_for 90 "the node $NODE marked down" node_down
  slurmd -f "$CONF" -N "$NODE"
  wait_for 30 "the node $NODE" node_idle
  echo "slurm-local-cluster: slurmd restarted"
}

status() {
  local down=0
  for d in munged slurmctld slurmd; do
    if alive "$d"; then echo "$d: running (pid $(pid_of "$d"))"; else echo "$d: not running"; down=1; fi
  done
  [[ $down == 0 ]] && SLURM_CONF=$CONF sinfo
  return $down
}

case ${1:-} in
  start) start ;;
  stop) stop ;;
  status) status ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  restart-controller) restart_controller "${2:-10}" ;;
  restart-node) restart_node ;;
  *) echo "usage: $0 start|stop|status|env|restart-controller [SECONDS]|restart-node" >&2; exit 2 ;;
esac
