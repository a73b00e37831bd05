#!/usr/bin/env bash
# End-to-end test of the deployed controller through ROS 1: a roscore on 127.0.0.1, the
# simulator behind the kart's topics (kart_sim_node), and kart_node. One lap of indoor180
# driven through ROS; then the odometry paused (the safe command follows within two control
# periods of the first missing message), NaN and out-of-range odometry (rejected and
# counted, never a NaN command). Skipped, saying so, where roscore cannot start. KEEP=1
# keeps the scratch directory (logs, summaries) for a look.
set -u
node=${KART_NODE:?set KART_NODE to kart_node}
sim_node=${KART_SIM_NODE:?set KART_SIM_NODE to kart_sim_node}
root=${KART_SOURCE_DIR:?set KART_SOURCE_DIR to the project root}
work=$(mktemp -d)
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

port=$((20000 + $$ % 20000))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_LOG_DIR=$work/ros_log
export PYTHONPATH=""  # roscore is Debian's Python; a pyenv's must not shadow its modules
cleanup() {
  pkill -INT -f "kart_node --config $work/" 2>/dev/null
  [ -n "${core:-}" ] && kill "$core" 2>/dev/null
  wait 2>/dev/null
  [ -z "${KEEP:-}" ] && rm -rf "$work"
}
trap cleanup EXIT
if ! command -v roscore >/dev/null; then
  echo "SKIPPED: roscore not installed (apt-get install ros-core-dev)"
  exit 0
fi
PATH=/usr/bin:$PATH roscore -p "$port" >"$work/roscore.log" 2>&1 &
core=$!
for _ in $(seq 100); do
  grep -q "started core service" "$work/roscore.log" && break
  sleep 0.2
done
if ! grep -q "started core service" "$work/roscore.log"; then
  echo "SKIPPED: roscore did not start: $(tail -3 "$work/roscore.log")"
  exit 0
fi

# run_pair NAME SIM_YAML_EXTRA: kart_node against the sim node until the sim node ends.
run_pair() {
  local name=$1 extra=$2
  printf 'track: %s/tracks/indoor180.csv\nlog: %s/%s_node.csv\n' "$root" "$work" "$name" >"$work/${name}_node.yaml"
  printf 'track: %s/tracks/indoor180.csv\nsummary: %s/%s_sim.json\n%s\n' "$root" "$work" "$name" "$extra" >"$work/${name}_sim.yaml"
  "$node" --config "$work/${name}_node.yaml" >"$work/${name}_node.out" 2>&1 &
  local pid=$!
  sleep 2  # the node computes its reference line, then subscribes
  "$sim_node" --config "$work/${name}_sim.yaml" >"$work/${name}_sim.out" 2>&1 || fail "$name: sim node: $(tail -2 "$work/${name}_sim.out")"
  kill -INT "$pid"
  wait "$pid" || fail "$name: kart_node exited $?: $(tail -3 "$work/${name}_node.out")"
}

# One lap through ROS.
run_pair lap "laps: 1
max_seconds: 60"
/usr/bin/python3 - "$work/lap_sim.json" "$work/lap_node.csv" <<'PY' || fail "lap: $(cat "$work/lap_sim.json")"
import csv, json, math, sys
sim = json.load(open(sys.argv[1]))
assert sim["laps_completed"] == 1 and sim["sim_status"] == "running", sim
assert 28.0 < sim["lap_times_s"][0] < 34.0, sim["lap_times_s"]  # the sim's own race: 30.80 s
assert sim["commands_received"] > 500, sim
rows = list(csv.DictReader(open(sys.argv[2])))
driving = [r for r in rows if r["safe_reason"] == "none"]
assert len(driving) > 550, len(driving)
for r in rows:
    for k in ("acc", "steer", "tv"):
        assert math.isfinite(float(r[k])), r
PY
grep -q "observations accepted [0-9][0-9][0-9]" "$work/lap_node.out" || fail "lap: $(tail -1 "$work/lap_node.out")"

# Faults: odometry paused for 1 s at 6 s, NaN for 0.5 s at 9 s, out of range at 11 s.
run_pair faults "laps: 5
max_seconds: 13
pause: {start_s: 6.0, duration_s: 1.0}
nan: {start_s: 9.0, duration_s: 0.5}
out_of_range: {start_s: 11.0, duration_s: 0.5}"
/usr/bin/python3 - "$work/faults_sim.json" "$work/faults_node.csv" <<'PY' || fail "faults: see above"
import csv, json, math, sys
sim = json.load(open(sys.argv[1]))
assert sim["sim_status"] == "running", sim
rows = list(csv.DictReader(open(sys.argv[2])))
pause = sim["pause_stamp"]  # ROS time of the first odometry withheld
after = [r for r in rows if float(r["t"]) >= pause]
first_stale = next(float(r["t"]) for r in after if r["safe_reason"] == "stale")
# Two control periods (0.1 s), and 20 ms for ROS's delivery of the last message.
assert first_stale - pause <= 0.12, first_stale - pause
braking = [r for r in after if float(r["t"]) < pause + 1.0 and r["safe_reason"] == "stale"]
assert len(braking) >= 15, len(braking)
assert all(float(r["acc"]) < 0.0 and float(r["tv"]) == 0.0 for r in braking[2:]), braking[:4]
recovered = [r for r in after if pause + 1.2 < float(r["t"]) < pause + 2.5]
assert recovered and all(r["safe_reason"] == "none" for r in recovered), recovered[:3]
for r in rows:
    for k in ("acc", "steer", "tv"):
        assert math.isfinite(float(r[k])), r
verdicts = {int(r["verdict"]) for r in rows}
assert 1 in verdicts and 2 in verdicts, verdicts  # kNotFinite, kOutOfRange seen
PY
line=$(tail -1 "$work/faults_node.out")
echo "$line" | grep -Eq "not finite [1-9][0-9]*, out of range [1-9][0-9]*" || fail "faults not counted: $line"
echo "$line" | grep -Eq "stale [1-9][0-9]*" || fail "no stale safe commands counted: $line"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "kart_node through ROS: all checks passed"
