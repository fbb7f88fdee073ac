#!/usr/bin/env bash
# A sweep as a Slurm job array on a real Slurm (extensive label): installs slurmctld, slurmd,
# slurm-client and munge if missing, starts munged, slurmctld and slurmd on loopback with a
# single-node slurm.conf for this machine, submits a sweep of 3 shards and its dependent merge
# with `qocsim sweep --slurm --submit`, waits (bounded), and compares the merged results byte for
# byte with the same sweep run locally. Every daemon it started is stopped by PID, whatever the
# outcome. Usage: slurm_sweep_test.sh QOCSIM SOURCE_DIR
set -euo pipefail
qocsim="$1"
source_dir="$2"
timeout_s=600

"$source_dir/scripts/setup" --slurm

work="$(mktemp -d /tmp/qocsim-slurm.XXXXXX)"
chmod 755 "$work"  # munged wants its socket's directories searchable by all
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$work"
}
trap cleanup EXIT

# Ports of our own, so a Slurm already on the machine is left alone.
base_port=$((20000 + $$ % 20000))
mkdir -p "$work"/{state,spool,munge}
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" 2>/dev/null
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
cat > "$work/slurm.conf" <<CONF
ClusterName=qocsimtest
SlurmctldHost=localhost
SlurmUser=$(id -un)
SlurmctldPort=$base_port
SlurmdPort=$((base_port + 1))
AuthType=auth/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=qocsim Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

# In the foreground, each in the background of this shell: their PIDs are known at once.
munged --foreground --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed" \
  > "$work/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.1; done
slurmctld -D -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 0.2; done
sinfo -h -o %T | grep -q idle || { echo "slurm test: the node never became idle" >&2; cat "$work/slurmctld.log" >&2; exit 1; }

cat > "$work/spec.yaml" <<SPEC
base: $source_dir/assets/scenes/paper_d1.yaml
set: {simulation.horizon: 1s, robots.count: 16}
axes:
  - key: controller.kappa
    values: [0.5, 1.25]
  - key: network.q_ul
    values: [0.9, 0.99]
seeds: {from: 1, count: 3}
outputs: [metrics, curves]
SPEC
cd "$work"
submitted="$("$qocsim" sweep spec.yaml --slurm --submit --array-size 3 --cpus 1 --time 10 \
  --partition qocsim --out "$work/cluster")"
echo "$submitted"
merge_job="$(echo "$submitted" | sed -n 's/.*merge job \([0-9]*\).*/\1/p')"
[ -n "$merge_job" ] || { echo "slurm test: no merge job id in: $submitted" >&2; exit 1; }

start=$SECONDS
state=""
while [ $((SECONDS - start)) -lt $timeout_s ]; do
  state="$(scontrol show job "$merge_job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')"
  case "$state" in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY) break ;; esac
  sleep 1
done
if [ "$state" != COMPLETED ]; then
  echo "slurm test: merge job $merge_job ended '$state' after $((SECONDS - start)) s" >&2
  cat "$work"/cluster/slurm/*.log >&2 || true
  exit 1
fi
echo "slurm test: the array and its merge completed in $((SECONDS - start)) s"
for k in 0 1 2; do grep -q '"shard": '"$k" "$work/cluster/shards/$k/.qocsim-sweep"; done

"$qocsim" sweep spec.yaml --out "$work/local" >/dev/null 2>&1
diff -r -x provenance.json -x .qocsim-output "$work/local/results" "$work/cluster/results"
cmp "$work/local/results/sweep.csv" "$work/cluster/results/sweep.csv"
echo "slurm test: the merged job array equals the local sweep byte for byte"
