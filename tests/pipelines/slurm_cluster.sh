#!/bin/sh
# A real two-node Slurm cluster on this machine, for the Slurm tests and the Slurm benchmark:
#   slurm_cluster.sh start DIR   munged, slurmctld and two slurmds (nodea, nodeb), each slurmd in
#                                its own network namespace joined to a bridge by a veth pair;
#                                prints "ready" once `sinfo` shows both nodes idle (exit 0), or the
#                                reason it cannot (exit 77 when this machine cannot run it: not
#                                root, Slurm or munge missing, no netns; exit 1 on a failure)
#   slurm_cluster.sh stop DIR    stops every daemon it started and removes every namespace, veth
#                                and bridge it made (safe to call twice, and after a failed start)
#   slurm_cluster.sh kill-node DIR nodea|nodeb
#                                the node dies: every process in its namespace (slurmd, slurmstepd,
#                                the tasks) is killed with -9
#   slurm_cluster.sh start-node DIR nodea|nodeb
#                                the node comes back: its slurmd started again
# The nodes: nodea has the feature "fast" (for --constraint), nodeb two "gpu" generic resources
# (gres.conf names /dev/null and /dev/zero as the two: Slurm wants a device file per GPU; with
# task/none nothing is bound, only counted — enough for --gres/--gpus).
# MaxArraySize is Slurm's default, 1001, written out: the tests cut arrays at it.
# Partitions: main (the default) gives each node 2 CPUs, as small clusters look; wide gives it 16
# (more than the machine has: config_overrides), for the thousands of one-second tasks of the
# array test, where Slurm's launch latency, not CPU, sets the pace (100 `true` tasks: 20 s on
# 2 x 2 CPUs, 8.5 s on 2 x 8, on a loaded 2-core machine).
# Everything lives in DIR (config, spool, state, logs, munge socket); the daemons use only the
# addresses this script made (10.231.N.1 on the bridge, .2 and .3 in the namespaces, N from the
# PID so two clusters never share a subnet) and a slurmctld port of their own.  Clients use
# SLURM_CONF=DIR/slurm.conf (DIR/env holds it).  Recipe: the design note's §10 (Running on Slurm).
set -u
cmd=${1:-}; dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }

stop() {
  d=$1
  [ -f "$d/names" ] || return 0
  . "$d/names"
  for f in "$d"/slurmd-*.pid "$d/slurmctld.pid" "$d/munged.pid"; do
    [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null
  done
  sleep 0.3
  for f in "$d"/slurmd-*.pid "$d/slurmctld.pid" "$d/munged.pid"; do
    [ -f "$f" ] && kill -9 "$(cat "$f")" 2>/dev/null
    rm -f "$f"
  done
  # Job steps left by a slurmd killed hard (slurmstepd of this cluster: its config is in DIR).
  for p in $(pgrep -f "slurmstepd" 2>/dev/null); do
    grep -qs "$d" "/proc/$p/environ" && kill -9 "$p" 2>/dev/null
  done
  for ns in $NS_A $NS_B; do ip netns del "$ns" 2>/dev/null; done
  ip link del "$BRIDGE" 2>/dev/null
  ip link del "${VETH}a" 2>/dev/null
  ip link del "${VETH}b" 2>/dev/null
  rm -f "$d/names"
  return 0
}

if [ "$cmd" = stop ]; then stop "$dir"; exit 0; fi
node_namespace() {  # nodea -> its namespace's name
  [ -f "$dir/names" ] || { echo "no cluster in $dir" >&2; exit 1; }
  . "$dir/names"
  case $1 in nodea) echo "$NS_A" ;; nodeb) echo "$NS_B" ;; *) echo "no node $1" >&2; exit 2 ;; esac
}
if [ "$cmd" = kill-node ]; then
  ns=$(node_namespace "${3:-}") || exit $?
  for p in $(ip netns pids "$ns"); do kill -9 "$p" 2>/dev/null; done
  rm -f "$dir/slurmd-$3.pid"
  exit 0
fi
if [ "$cmd" = start-node ]; then
  ns=$(node_namespace "${3:-}") || exit $?
  export PATH=$PATH:/usr/sbin:/sbin SLURM_CONF="$dir/slurm.conf"
  nsenter --net="/run/netns/$ns" slurmd -N "$3" || { echo "slurmd $3 did not start" >&2; exit 1; }
  exit 0
fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop|kill-node|start-node DIR [NODE]" >&2; exit 2; }

skip() { echo "skip: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "not root (network namespaces and slurmd need root)"
for p in slurmctld slurmd munged sinfo sbatch ip nsenter runuser; do
  command -v "$p" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin:/sbin command -v "$p" >/dev/null 2>&1 ||
    skip "$p is not installed (apt-get install slurm-wlm munge iproute2 util-linux)"
done
export PATH=$PATH:/usr/sbin:/sbin
[ -r /etc/munge/munge.key ] || skip "no /etc/munge/munge.key (the munge package makes it)"
id munge >/dev/null 2>&1 || skip "no user munge (the munge package makes it)"

mkdir -p "$dir" && dir=$(cd "$dir" && pwd)
n=$(( $$ % 200 + 20 ))
tag=$(( $$ % 100000 ))
cat > "$dir/names" <<EOF
NS_A=exsl${tag}a
NS_B=exsl${tag}b
BRIDGE=exslbr${tag}
VETH=exslv${tag}
NET=10.231.$n
PORT=$(( 17000 + $$ % 2000 ))
EOF
. "$dir/names"
fail() { echo "slurm cluster: $*" >&2; for f in "$dir"/*.log; do [ -f "$f" ] && { echo "== $f" >&2; tail -n 15 "$f" >&2; }; done; stop "$dir"; exit 1; }

# Network: a bridge here, one namespace per node with a veth into the bridge.
ip link add "$BRIDGE" type bridge || skip "cannot create a bridge (no CAP_NET_ADMIN)"
ip addr add "$NET.1/24" dev "$BRIDGE" && ip link set "$BRIDGE" up || fail "bridge address"
i=2
for node in a b; do
  ns=$(eval echo "\$NS_$(echo $node | tr a-b A-B)")
  ip netns add "$ns" || fail "netns add $ns"
  ip link add "$VETH$node" type veth peer name "${VETH}p$node" || fail "veth"
  ip link set "${VETH}p$node" netns "$ns" || fail "veth into $ns"
  ip link set "$VETH$node" master "$BRIDGE" up || fail "veth on the bridge"
  nsenter --net="/run/netns/$ns" sh -c "ip link set lo up && ip addr add $NET.$i/24 dev ${VETH}p$node && ip link set ${VETH}p$node up" ||
    fail "addresses in $ns"
  i=$((i + 1))
done

# munge: our own daemon and socket (the key is the package's), run as user munge.
mkdir -p "$dir/munge" && chown munge:munge "$dir/munge" && chmod 0755 "$dir/munge" && chmod a+x "$dir"
runuser -u munge -- munged --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" --key-file=/etc/munge/munge.key ||
  fail "munged did not start"
cp "$dir/munge/munged.pid" "$dir/munged.pid"

mkdir -p "$dir/state" "$dir/spool/nodea" "$dir/spool/nodeb"
cat > "$dir/slurm.conf" <<EOF
ClusterName=explicatest
SlurmctldHost=localhost($NET.1)
SlurmctldPort=$PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=task=1
JobAcctGatherParams=OverMemoryKill
ReturnToService=2
SlurmdTimeout=30
MinJobAge=600
MaxArraySize=1001
KillWait=2
GresTypes=gpu
SlurmdParameters=config_overrides
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd-%n.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd-%n.log
NodeName=nodea NodeAddr=$NET.2 CPUs=16 RealMemory=8000 Feature=fast State=UNKNOWN
NodeName=nodeb NodeAddr=$NET.3 CPUs=16 RealMemory=8000 Gres=gpu:2 State=UNKNOWN
PartitionName=main Nodes=nodea,nodeb Default=YES MaxTime=INFINITE MaxCPUsPerNode=2 State=UP
PartitionName=wide Nodes=nodea,nodeb MaxTime=INFINITE State=UP
EOF
echo "NodeName=nodeb Name=gpu File=/dev/null,/dev/zero" > "$dir/gres.conf"
echo "export SLURM_CONF=$dir/slurm.conf" > "$dir/env"
export SLURM_CONF="$dir/slurm.conf"

slurmctld -i || fail "slurmctld did not start"
for node in a b; do
  ns=$(eval echo "\$NS_$(echo $node | tr a-b A-B)")
  # nsenter, not `ip netns exec`: that remounts /sys without cgroups and slurmd exits.
  nsenter --net="/run/netns/$ns" slurmd -N "node$node" || fail "slurmd node$node did not start"
done
t=0
while :; do
  states=$(sinfo -h -N -o %t 2>/dev/null | sort -u | tr '\n' ' ')
  [ "$states" = "idle " ] && break
  t=$((t + 1))
  [ $t -gt 150 ] && fail "nodes not idle within 15 s (sinfo: $states)"
  sleep 0.1
done
echo ready
