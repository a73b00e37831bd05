#!/usr/bin/env bash
# `kart campaign --backend slurm` against a real one-node Slurm cluster on loopback: munged,
# slurmctld and slurmd started here with their own config, state and ports. A tiny campaign
# (3 one-lap races) submitted as a job array ends with the same table as the local
# back-end's; --status shows where the runs stand; a cancelled task is recorded as failed by
# the last job; resubmitting with --retry-failed submits only that run. Skipped, saying
# so, where Slurm cannot be started (not installed, not root). KEEP=1 keeps the scratch
# directory.
set -u
source "$(dirname "$0")/cli_test_lib.sh"
[ -n "${KEEP:-}" ] && trap - EXIT

skip() {
  echo "SKIPPED: $*"
  exit 0
}
for program in munged mungekey slurmctld slurmd sbatch squeue scancel; do
  command -v "$program" >/dev/null || PATH=$PATH:/usr/sbin command -v "$program" >/dev/null ||
    skip "$program not installed (apt-get install slurm-wlm munge)"
done
export PATH=$PATH:/usr/sbin
[ "$(id -u)" = 0 ] || skip "starting slurmd needs root"

# The cluster: one node, two CPUs, ports of its own.
cluster=$work/cluster
mkdir -p "$cluster"/{state,spool,log}
chmod 700 "$cluster"
port=$((30000 + $$ % 20000))
mungekey --create --keyfile="$cluster/munge.key" || skip "mungekey failed"
chmod 400 "$cluster/munge.key"
daemons=""  # their pids, as they start
stop_cluster() {
  [ -n "$daemons" ] && kill $daemons 2>/dev/null
  for _ in $(seq 50); do
    kill -0 $daemons 2>/dev/null || break
    sleep 0.2
  done
  [ -n "$daemons" ] && kill -KILL $daemons 2>/dev/null
  [ -z "${KEEP:-}" ] && rm -rf "$work"
}
started() {  # NAME: its pid, once its pid file is written
  for _ in $(seq 50); do
    [ -s "$cluster/$1.pid" ] && break
    sleep 0.1
  done
  [ -s "$cluster/$1.pid" ] || skip "$1 wrote no pid file: $(tail -2 "$cluster/log/$1".* 2>/dev/null)"
  daemons="$daemons $(cat "$cluster/$1.pid")"
}
trap stop_cluster EXIT
munged --force --socket="$cluster/munge.sock" --key-file="$cluster/munge.key" \
  --log-file="$cluster/log/munged.log" --pid-file="$cluster/munged.pid" \
  --seed-file="$cluster/munged.seed" || skip "munged did not start"
started munged
cat >"$cluster/slurm.conf" <<CONF
ClusterName=karttest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$cluster/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/log/slurmctld.log
SlurmdLogFile=$cluster/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
KillWait=5
MinJobAge=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=kart Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$cluster/slurm.conf
slurmctld -f "$SLURM_CONF" >"$cluster/log/slurmctld.out" 2>&1 || skip "slurmctld did not start: $(tail -2 "$cluster/log/slurmctld.out")"
started slurmctld
slurmd -f "$SLURM_CONF" -N localhost >"$cluster/log/slurmd.out" 2>&1 || skip "slurmd did not start: $(tail -2 "$cluster/log/slurmd.out")"
started slurmd
for _ in $(seq 60); do
  sinfo --noheader --format=%t 2>/dev/null | grep -q idle && break
  sleep 0.5
done
sinfo --noheader --format=%t 2>/dev/null | grep -q idle ||
  skip "the Slurm node did not come up: $(tail -3 "$cluster/log/slurmctld.log")"

cat >"$work/tiny.yaml" <<YAML
name: tiny
timeout_s: 300
base:
  track: $root/tracks/indoor180.csv
  laps: 1
sweep:
  race.ocp.weights.torque_vectoring: [0, 0.1, 0.2]
slurm:
  cpus_per_task: 1
  partition: kart
YAML

expect 0 "3/3 runs done" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/local" --jobs 2 --no-figures

# On Slurm, waiting for it: the same table.
expect 0 "3/3 runs done \(3 run on Slurm\)" -- \
  "$kart" campaign --config "$work/tiny.yaml" --out "$work/slurm" --backend slurm --wait --no-figures
[ "$(deterministic "$work/local/table.csv")" = "$(deterministic "$work/slurm/table.csv")" ] ||
  fail "Slurm's table differs from the local one: $(deterministic "$work/slurm/table.csv") vs $(deterministic "$work/local/table.csv")"
grep -q "^#SBATCH --array=0-2$" "$work/slurm/slurm/array_1.sh" || fail "job script: $(cat "$work/slurm/slurm/array_1.sh")"
grep -q "^#SBATCH --partition='kart'$" "$work/slurm/slurm/array_1.sh" || fail "no partition in the job script"
grep -q "^#SBATCH --time=5$" "$work/slurm/slurm/array_1.sh" || fail "time limit not from timeout_s"
for id in 000 001 002; do
  [ "$(cat "$work/slurm/runs/$id/exit_status")" = 0 ] || fail "run $id: no exit status 0"
  grep -q "localhost\|$(hostname)" "$work/slurm/runs/$id/slurm_task" || fail "run $id: no slurm_task"
done
expect 0 "3 runs: 3 done, 0 running, 0 queued, 0 failed, 0 pending" -- "$kart" campaign --status "$work/slurm"
# Again: nothing left to submit.
expect 0 "nothing to submit, 3 runs found done" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/slurm" --backend slurm

# One task cancelled while queued (two CPUs: the third task waits): the last job records it
# as failed, the campaign exits 1; --status says so; resubmitted, only it runs.
out=$("$kart" campaign --config "$work/tiny.yaml" --out "$work/cancel" --backend slurm --no-figures 2>&1)
job=$(echo "$out" | sed -n 's/.*Slurm job array \([0-9]*\).*/\1/p')
[ -n "$job" ] || fail "no job id in: $out"
scancel "${job}_2"
expect 2 "a Slurm submission of this directory is queued or running" -- \
  "$kart" campaign --config "$work/tiny.yaml" --out "$work/cancel"
expect 2 "a Slurm submission of this directory is queued or running" -- \
  "$kart" campaign --config "$work/tiny.yaml" --out "$work/cancel" --backend slurm
for _ in $(seq 240); do
  [ -f "$work/cancel/table.csv" ] && ! squeue --noheader | grep -q . && break
  sleep 0.5
done
sleep 1
grep -q "^002,0.2,failed,.*the Slurm task never started (cancelled)" "$work/cancel/table.csv" ||
  fail "the cancelled task: $(cat "$work/cancel/table.csv")"
expect 0 "3 runs: 2 done, 0 running, 0 queued, 1 failed, 0 pending" -- "$kart" campaign --status "$work/cancel"
expect 0 "3/3 runs done \(1 run on Slurm\)" -- \
  "$kart" campaign --config "$work/tiny.yaml" --out "$work/cancel" --backend slurm --retry-failed --wait --no-figures
[ "$(deterministic "$work/local/table.csv")" = "$(deterministic "$work/cancel/table.csv")" ] ||
  fail "the resubmitted campaign's table differs: $(deterministic "$work/cancel/table.csv")"
grep -q "^#SBATCH --array=0-0$" "$work/cancel/slurm/array_2.sh" || fail "the resubmission was not of one run"

# Slurm refusing the job: one clear line, exit 2.
expect 2 "sbatch.*[Ii]nvalid partition" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/bad" --backend slurm --partition nosuch

finish "kart campaign on Slurm"
