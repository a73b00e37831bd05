#!/usr/bin/env bash
# End-to-end test of the deployed controller through ROS 1: a roscore on 127.0.0.1, the
# simulator behind the kart's topics (kart_sim_node), and kart_node. One lap of indoor180
# driven through ROS; then the odometry paused (the safe command follows within two control
# periods of the first missing message), NaN and out-of-range odometry (rejected and
# counted, never a NaN command), messages in the wrong frame (dropped and counted), and
# failing solves (the safe command after the third). Then the real-kart workflow: a lap
# recorded (by the driving node, and by a second node that only listens, as it would to a
# human driver), `kart train` on the recording, the trained GP deployed, and the shipped GP
# deployed. Skipped, saying so, where roscore cannot start. KEEP=1 keeps the scratch
# directory (logs, summaries) for a look.
set -u
node=${KART_NODE:?set KART_NODE to kart_node}
sim_node=${KART_SIM_NODE:?set KART_SIM_NODE to kart_sim_node}
root=${KART_SOURCE_DIR:?set KART_SOURCE_DIR to the project root}
kart=${KART_CLI:?set KART_CLI to the kart command line}
work=$(mktemp -d)
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

port=$((20000 + $$ % 20000))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_HOSTNAME=127.0.0.1 ROS_LOG_DIR=$work/ros_log
export PYTHONPATH=""  # roscore is Debian's Python; a pyenv's must not shadow its modules
cleanup() {
  pkill -INT -f "kart_node --config $work/" 2>/dev/null
  pkill -INT -f "kart_sim_node --config $work/" 2>/dev/null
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

# ready OUT: waits (up to 60 s) until the node writing OUT has built its controller and
# runs its loop (it says "... at 20 Hz, ..."); then sleeps a little for the subscriptions.
ready() {
  for _ in $(seq 600); do
    grep -q " Hz, " "$1" 2>/dev/null && break
    sleep 0.1
  done
  grep -q " Hz, " "$1" || fail "the node did not start: $(tail -2 "$1")"
  sleep 0.5
}

# run_pair NAME SIM_YAML_EXTRA [NODE_YAML_EXTRA]: kart_node against the sim node until the
# sim node ends.
run_pair() {
  local name=$1 extra=$2 node_extra=${3:-}
  printf 'track: %s/tracks/indoor180.csv\nlog: %s/%s_node.csv\n%s\n' "$root" "$work" "$name" "$node_extra" >"$work/${name}_node.yaml"
  printf 'track: %s/tracks/indoor180.csv\nsummary: %s/%s_sim.json\n%s\n' "$root" "$work" "$name" "$extra" >"$work/${name}_sim.yaml"
  "$node" --config "$work/${name}_node.yaml" >"$work/${name}_node.out" 2>&1 &
  local pid=$!
  ready "$work/${name}_node.out"
  "$sim_node" --config "$work/${name}_sim.yaml" >"$work/${name}_sim.out" 2>&1 || fail "$name: sim node: $(tail -2 "$work/${name}_sim.out")"
  kill -INT "$pid"
  wait "$pid" || fail "$name: kart_node exited $?: $(tail -3 "$work/${name}_node.out")"
}

# One lap through ROS; the loop at SCHED_FIFO with its memory locked where this machine
# allows it (root, CAP_SYS_NICE).
realtime=""
if chrt -f 10 true 2>/dev/null; then
  realtime="realtime: {priority: 10, lock_memory: true}"
else
  echo "note: SCHED_FIFO not permitted here; the lap runs at normal priority"
fi
run_pair lap "laps: 1
max_seconds: 60" "$realtime"
if [ -n "$realtime" ]; then
  grep -q "at 20 Hz, SCHED_FIFO priority 10, memory locked" "$work/lap_node.out" || fail "lap: not real-time: $(head -3 "$work/lap_node.out")"
fi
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
resume = sim["resume_stamp"]  # and of the first published again
assert 0.95 < resume - pause < 1.5, (pause, resume)  # 1 s of sim time
after = [r for r in rows if float(r["t"]) >= pause]
first_stale = next(float(r["t"]) for r in after if r["safe_reason"] == "stale")
# Two control periods (0.1 s), and 20 ms for ROS's delivery of the last message.
assert first_stale - pause <= 0.12, first_stale - pause
braking = [r for r in after if float(r["t"]) < resume and r["safe_reason"] == "stale"]
assert len(braking) >= 15, len(braking)
assert all(float(r["acc"]) < 0.0 and float(r["tv"]) == 0.0 for r in braking[2:]), braking[:4]
# Fresh messages give the kart back at once (the supervisor does not latch), and it drives.
recovered = [r for r in after if resume + 0.2 < float(r["t"]) < resume + 1.5]
bad = [(r["t"], r["source"], r["safe_reason"], r["compute_ms"]) for r in recovered
       if r["safe_reason"] != "none"]
assert recovered and not bad, bad
for r in rows:
    for k in ("acc", "steer", "tv"):
        assert math.isfinite(float(r[k])), r
verdicts = {int(r["verdict"]) for r in rows}
assert 1 in verdicts and 2 in verdicts, verdicts  # kNotFinite, kOutOfRange seen
PY
line=$(tail -1 "$work/faults_node.out")
echo "$line" | grep -Eq "not finite [1-9][0-9]*, out of range [1-9][0-9]*" || fail "faults not counted: $line"
echo "$line" | grep -Eq "stale [1-9][0-9]*" || fail "no stale safe commands counted: $line"

# The simulator's odometry and IMU in a frame the node does not expect: every message dropped
# and counted, only safe commands.
run_pair frames "laps: 1
max_seconds: 2
topics: {body_frame: base_footprint}"
line=$(tail -1 "$work/frames_node.out")
echo "$line" | grep -Eq "observations accepted 0,.*wrong frame [1-9][0-9]+;" || fail "wrong frames: $line"
/usr/bin/python3 - "$work/frames_node.csv" <<'PY' || fail "wrong frames: not the safe command"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert rows and all(r["safe_reason"] == "stale" and not r["observation_t"] for r in rows)
PY

# Solver failures injected for 1 s, 5 s after the first accepted observation.
run_pair solver "laps: 5
max_seconds: 10" "faults: {solver_failure: {start_s: 5.0, duration_s: 1.0}}"
/usr/bin/python3 - "$work/solver_sim.json" "$work/solver_node.csv" <<'PY' || fail "solver failures: see above"
import csv, json, math, sys
sim = json.load(open(sys.argv[1]))
assert sim["sim_status"] == "running", sim
rows = [r for r in csv.DictReader(open(sys.argv[2])) if r["observation_t"]]  # while the sim ran
failed = [k for k, r in enumerate(rows) if r["solver_failed"] == "1"]
first = failed[0]
assert failed == list(range(first, len(rows))), "from the first failure on, every step failed"
# The first two failures ride on the last plan; from the third (the supervisor's
# max_solver_failures) on, the safe command: braking, no torque vectoring. From the fifth,
# the NMPC's own safe stop (after its max_consecutive_failures, 5), which latches: it still brakes
# after the window's end, down to a stop.
assert [rows[first + i]["safe_reason"] for i in range(3)] == ["none", "none", "solver_failures"]
safe = rows[first + 2:]
assert len(safe) > 40, len(safe)
assert all(r["safe_reason"] == "solver_failures" for r in safe), [r["safe_reason"] for r in safe]
assert all(float(r["acc"]) < 0.0 and float(r["tv"]) == 0.0 for r in safe), safe[:3]
assert all(r["source"] == "safe_stop" for r in rows[first + 5:]), rows[first + 5]["source"]
vx = [float(r["vx"]) for r in safe]
assert vx[-1] < vx[0] - 3.0, (vx[0], vx[-1])
for r in rows:
    for k in ("acc", "steer", "tv"):
        assert math.isfinite(float(r[k])), r
PY
line=$(tail -1 "$work/solver_node.out")
echo "$line" | grep -Eq "solver failures [1-9][0-9]*, no command" || fail "solver failures not counted: $line"

# The real-kart workflow. One lap with the sensors as noisy as `kart collect`'s, the driving
# node writing its data set, a second node only listening (as to a human driver) writing its.
noise='sim:
  sensors:
    seed: 4
    pose: {noise_std: 0.02, angle_noise_std: 0.005}
    velocity: {noise_std: 0.02, angle_noise_std: 0.005}
    imu: {noise_std: 0.1}'
printf 'mode: record\ntrack: %s/tracks/indoor180.csv\nlog: %s/listen_node.csv\ndataset: %s/listen_dataset.csv\n' "$root" "$work" "$work" >"$work/listen_node.yaml"
"$node" --config "$work/listen_node.yaml" __name:=kart_recorder >"$work/listen_node.out" 2>&1 &
listener=$!
ready "$work/listen_node.out"
run_pair record "laps: 1
max_seconds: 60
truth: $work/record_truth.csv
$noise" "dataset: $work/record_dataset.csv"
kill -INT "$listener"
wait "$listener" || fail "listening kart_node exited $?: $(tail -3 "$work/listen_node.out")"
/usr/bin/python3 - "$work" <<'PY' || fail "record: see above"
import bisect, csv, json, math, sys
work = sys.argv[1]
sim = json.load(open(f"{work}/record_sim.json"))
assert sim["laps_completed"] == 1, sim
drive = list(csv.DictReader(open(f"{work}/record_dataset.csv")))
listen = list(csv.DictReader(open(f"{work}/listen_dataset.csv")))
columns = "t,lap,x,y,yaw,s,e_y,e_psi,vx,vy,yaw_rate,acc_cmd,steer,tv,dvy,dyaw_rate".split(",")
assert list(drive[0].keys()) == columns and list(listen[0].keys()) == columns
assert len(drive) > 500 and len(listen) > 500, (len(drive), len(listen))
# The targets against the plant's true accelerations at the same instant.
truth = list(csv.DictReader(open(f"{work}/record_truth.csv")))
stamps = [float(r["stamp"]) for r in truth]
def rmse(data, key):
    total = 0.0
    for d in data:
        t = float(d["t"])
        k = min(range(max(0, bisect.bisect(stamps, t) - 1), min(len(stamps), bisect.bisect(stamps, t) + 1)),
                key=lambda i: abs(stamps[i] - t))
        assert abs(stamps[k] - t) < 0.006, (t, stamps[k])
        total += (float(d[key]) - float(truth[k][key])) ** 2
    return math.sqrt(total / len(data))
for name, data in (("drive", drive), ("listen", listen)):
    e_dvy, e_dyaw = rmse(data, "dvy"), rmse(data, "dyaw_rate")
    print(f"{name}: {len(data)} samples, target RMSE dvy {e_dvy:.3f} m/s^2, dyaw_rate {e_dyaw:.3f} rad/s^2")
    # kart collect's pipeline on these sensors, one lap in process: 0.115 / 0.14; through
    # ROS (a different drive, the loop's uneven grid) 0.110-0.121 / 0.17-0.32.
    assert e_dvy < 0.25 and e_dyaw < 0.5, (e_dvy, e_dyaw)
# What the listener heard is what the driver sent: the driver's command in force at the same
# tick or one either side. (The two nodes' 20 Hz loops run at an arbitrary phase to each
# other and each reads the newest 100 Hz message, so the driver's sample nearest in time may
# be from its tick before or after the listener's; and the command the driver sent at a tick
# may arrive before the listener's tick.) Commands change every tick (steering and torque
# vectoring are continuous), so an equal triple from another tick is no accident.
drive_t = [float(d["t"]) for d in drive]
command = lambda d: tuple(float(d[k]) for k in ("acc_cmd", "steer", "tv"))
matched = ok = 0
for d in listen:
    t = float(d["t"])
    k = min(range(len(drive)), key=lambda i: abs(drive_t[i] - t))
    if abs(drive_t[k] - t) > 0.025 or not 0 < k < len(drive) - 1:  # the same 50 ms tick
        continue
    matched += 1
    heard = command(d)
    ok += any(all(abs(a - b) < 1e-6 for a, b in zip(heard, command(drive[j]))) for j in (k - 1, k, k + 1))
# How many listener samples have a driver sample in the same tick depends on the scheduler
# (a loaded machine delays ticks of either node: 526 of 605 seen under ctest -j2), not on the
# nodes; half a lap still holds hundreds of commands to compare.
assert matched > len(listen) // 2, (matched, len(listen))
assert ok > 0.95 * matched, (ok, matched)
print(f"listener: {ok} of {matched} samples with the driver's command in force")
PY

# Train on the driving node's recording (validated on the listener's, so not independent),
# then deploy it. The grey box (the nominal model plus a GP of its residual) must predict
# better than the nominal model on both targets.
printf 'prior: nominal\n' >"$work/train.yaml"
"$kart" train --data "$work/record_dataset.csv" --validation "$work/listen_dataset.csv" \
  --config "$work/train.yaml" --out "$work/gp/model.json" >"$work/train.out" 2>&1 ||
  fail "kart train: $(tail -3 "$work/train.out")"
/usr/bin/python3 - "$work/gp/train_report.json" <<'PY' || fail "kart train: see above"
import json, sys
rmse = json.load(open(sys.argv[1]))["rmse"]
for target in ("dvy", "dyaw_rate"):
    assert rmse["nn"][target] < 0.8 * rmse["nominal"][target], rmse
    assert rmse["sod"][target] < 0.8 * rmse["nominal"][target], rmse
print(f"the recorded grey box: NN RMSE {rmse['nn']['dvy']:.3f} / {rmse['nn']['dyaw_rate']:.3f},"
      f" nominal {rmse['nominal']['dvy']:.3f} / {rmse['nominal']['dyaw_rate']:.3f}")
PY

# deployed NAME STEPS MIN_SOLVED [MIN_FRACTION]: checks the node log of a deployment: the launch
# rule below 3 m/s, then of the next STEPS steps (0: all) at least MIN_SOLVED, and at least
# MIN_FRACTION of them, on solves of their own, and none a safe command: a failed solve drives
# on the last plan (source "fallback"), as the supervisor allows twice in a row, or on the
# nominal backup's solve ("backup"). Every command finite and within the kart's ranges
# (models/kart.yaml: acc_cmd in [-4.2, 2], |steer| <= 0.5, |tv| <= 1.7). Prints the counts of
# the steps' sources and the missed deadlines first, so that a failure shows them.
deployed() {
  /usr/bin/python3 - "$2" "$3" "${4:-0}" "$work/$1_node.csv" <<'PY' || fail "$1: see above"
import collections, csv, math, sys
steps, min_solved, min_fraction = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
logged = list(csv.DictReader(open(sys.argv[4])))
rows = [r for r in logged if r["observation_t"]]
first = next(k for k, r in enumerate(rows) if r["source"] != "launch")
driven = rows[first:first + steps] if steps else rows[first:]
solved = sum(r["source"] == "solver" and r["solver_failed"] == "0" for r in driven)
print(f"{len(logged)} ticks, {len(rows)} with an observation,",
      f"{sum(r['deadline_missed'] == '1' for r in logged)} over the period;",
      f"{solved} of the {len(driven)} after the launch on its solves:",
      dict(collections.Counter((r["source"], r["safe_reason"]) for r in rows)))
assert first < 60 and all(r["source"] == "launch" for r in rows[:first]), "launch first"
assert len(driven) >= min_solved, len(driven)
assert solved >= min_solved and solved >= min_fraction * len(driven), (solved, len(driven))
assert all(r["safe_reason"] == "none" for r in driven), [r["safe_reason"] for r in driven]
for r in rows:
    acc, steer, tv = (float(r[k]) for k in ("acc", "steer", "tv"))
    assert all(map(math.isfinite, (acc, steer, tv))), r
    assert -4.2 <= acc <= 2.0 and abs(steer) <= 0.5 and abs(tv) <= 1.7, r
PY
}

# The recorded grey box through ROS. One lap of one driver's line is thin data, and a GP
# trained on it plans where the driver never went (docs/gp.md, "What makes learning pay"): in
# process (kart race) it drives from a few seconds to half a lap.
# So the check is the deployment, not the racing: the node builds its LbNMPC from the file
# and drives the first straight (1.5 s after the launch) on its own solves (28 of its 30
# steps at least), and whatever follows, every command is finite and within range.
run_pair recorded "laps: 1
max_seconds: 6" "controller: gp
gp_model: $work/gp/model.json"
deployed recorded 30 28

# The shipped GP (models/gp/indoor180.json, from ten `kart collect` laps), which races, through
# ROS for 10 s, on the track, no safe command, and at least 100 of its steps after the launch,
# and 80 % of them, on its own solves. On this machine, idle or beside two or four busy loops,
# 159-162 of 160-162 (in one run the 111th solve failed and it drove on the last plan; in one
# a solve was the nominal backup's, gp.nominal_backup). The loop runs in real time, so a
# starved machine drives fewer steps and more of them on the last plan: one CI run had
# observations at 175 of the 200 ticks and 117 of its 135 driven steps on its own solves.
# It learns while it drives (gp.online), within the node's time limit per step.
run_pair deploy "laps: 1
max_seconds: 10" "controller: gp
gp_model: $root/models/gp/indoor180.json
gp: {online: {enabled: true}}"
grep -q "learnt online: [0-9]* points added" "$work/deploy_node.out" ||
  fail "deploy: the node did not say what it learnt: $(tail -3 "$work/deploy_node.out")"
/usr/bin/python3 - "$work/deploy_sim.json" <<'PY' || fail "deploy: see above"
import json, sys
sim = json.load(open(sys.argv[1]))
assert sim["sim_status"] == "running" and sim["sim_time_s"] > 9.9, sim
PY
deployed deploy 0 100 0.8

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "kart_node through ROS: all checks passed"
