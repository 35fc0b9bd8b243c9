#!/usr/bin/env bash
# A sweep on a real Slurm: starts munged, slurmctld and slurmd on this machine (one node, its
# own config, spool, state, munge socket and ports in a temporary folder: nothing global is
# touched), submits scripts/sweep.sbatch as a job array and the merge as a dependent job, as
# docs/sweeps.md shows, waits, and checks that the merged results.csv is byte-identical to a
# single local run. Stops the daemons it started by their pids.
#
#   tests/cluster/slurm_sweep_test.sh FMPC_BINARY SOURCE_DIR [SPEC]
#
# Exit code 0 on success, 1 on a failed check, 77 (ctest: skipped) when Slurm or munge is not
# installed or the daemons cannot start here, with the reason.
set -uo pipefail
FMPC=$(realpath "$1")
SRC=$(realpath "$2")
SPEC=$(realpath "${3:-$SRC/data/sweeps/capturability_atlas.yaml}")
TASKS=3

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }

for tool in munged slurmctld slurmd sbatch squeue scontrol; do
  command -v "$tool" >/dev/null || skip "$tool not found (Debian packages slurm-wlm and munge: scripts/setup.sh)"
done
[ "$(id -u)" -eq 0 ] || skip "the single-node Slurm needs root (slurmd runs jobs as their user)"

WORK=$(mktemp -d /tmp/fmpc_slurm.XXXXXX)
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  if [ "${KEEP:-0}" != 1 ]; then rm -rf "$WORK"; fi
}
trap cleanup EXIT
mkdir -p "$WORK"/{munge,state,spool,log,run}

# munge: a fresh key and a socket of our own.
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 700 "$WORK/munge"
chmod 400 "$WORK/munge/munge.key"
MUNGE_SOCKET="$WORK/munge/munge.socket"
munged --force --socket="$MUNGE_SOCKET" --key-file="$WORK/munge/munge.key" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" \
  --seed-file="$WORK/munge/munged.seed" ||
  skip "munged did not start: $(tail -3 "$WORK/munge/munged.log" 2>/dev/null)"
for _ in $(seq 50); do [ -s "$WORK/munge/munged.pid" ] && break; sleep 0.1; done
[ -s "$WORK/munge/munged.pid" ] || skip "munged wrote no pid file"
PIDS+=("$(cat "$WORK/munge/munged.pid")")

# Ports of our own, so that another test's cluster on this machine does not answer.
PORT=$((20000 + (RANDOM % 20000) * 2))
HOST=$(hostname -s)
CPUS=$(nproc)
export SLURM_CONF="$WORK/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=fmpctest
SlurmctldHost=$HOST
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool/slurmd.%n
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -i -f "$SLURM_CONF" >"$WORK/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" -N "$HOST" >"$WORK/log/slurmd.out" 2>&1 &
PIDS+=($!)
up=0
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
if [ $up != 1 ]; then
  echo "--- slurmctld log"; tail -20 "$WORK/log/slurmctld.log" "$WORK/log/slurmctld.out" 2>/dev/null
  echo "--- slurmd log"; tail -20 "$WORK/log/slurmd.log" "$WORK/log/slurmd.out" 2>/dev/null
  skip "the single-node Slurm did not come up within 20 s (daemon logs above)"
fi
echo "slurm: node $HOST with $CPUS CPUs up (ports $PORT, $((PORT + 1)))"

# The job array and the dependent merge, as in docs/sweeps.md; --array and --cpus-per-task on
# the command line override the script's #SBATCH lines (this node has $CPUS CPUs).
cd "$WORK"
export SPEC FMPC OUT="$WORK/out"
jid=$(sbatch --parsable --array=1-$TASKS --cpus-per-task=1 --output="$WORK/log/task_%a.out" \
  "$SRC/scripts/sweep.sbatch") || fail "sbatch refused the job array"
echo "slurm: job array $jid submitted ($TASKS tasks)"
sbatch --parsable --wait --dependency=afterok:"$jid" --output="$WORK/log/merge.out" \
  --wrap "\"$FMPC\" sweep merge --out \"$OUT/merged\" \"$OUT\"/shard_*" >/dev/null ||
  { tail -n 20 "$WORK"/log/*.out; fail "the merge job failed"; }
for k in $(seq $TASKS); do
  [ -f "$OUT/shard_$k/results.csv" ] || { cat "$WORK/log/task_$k.out"; fail "task $k wrote no results.csv"; }
  # The task took its shard from the array variables: manifest.json says shard k of TASKS.
  /usr/bin/python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))["shard"]
sys.exit(0 if (s["index"], s["count"]) == (int(sys.argv[2]), int(sys.argv[3])) else 1)' \
    "$OUT/shard_$k/manifest.json" "$k" "$TASKS" ||
    fail "task $k: manifest.json does not say shard $k of $TASKS"
done

"$FMPC" sweep "$SPEC" --out "$WORK/local" --jobs 2 --progress lines >"$WORK/log/local.log" 2>&1 ||
  fail "the local reference run failed"
cmp "$WORK/local/results.csv" "$OUT/merged/results.csv" ||
  fail "merged results.csv differs from the single local run"
echo "slurm: $(($(wc -l <"$OUT/merged/results.csv") - 1)) rows merged from $TASKS array tasks, byte-identical to the local run"
