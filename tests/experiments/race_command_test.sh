#!/usr/bin/env bash
# End-to-end test of `kart race`: one lap of indoor180 with the nominal NMPC (the RTI, the
# default, and Ipopt) writes its files, completes the lap and keeps the footprint on the
# track; the LbNMPC races two laps on its own solves; the compute time charged to the
# plant (--latency) is reported; bad input exits 2.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

expect 0 "race: indoor180, nominal, rti, 1/1 laps" -- "$kart" race --track "$root/tracks/indoor180.csv" --laps 1 --out "$work/r"
for file in log.csv horizon.csv sim_log.csv summary.json; do
  [ -s "$work/r/$file" ] || fail "missing $work/r/$file"
done
summary="$work/r/summary.json"
for key in track controller laps_requested laps_completed lap_times_s crashed \
  max_track_violation_m solve_ms feedback_ms deadline_misses one_step_rmse sim_time_s \
  wall_time_s; do
  grep -q "\"$key\"" "$summary" || fail "summary lacks $key"
done
grep -q '"laps_completed": 1' "$summary" || fail "lap not completed: $(cat "$summary")"
grep -q '"crashed": false' "$summary" || fail "crashed: $(cat "$summary")"
grep -q '"max_track_violation_m": 0.0' "$summary" || fail "left the track: $(cat "$summary")"
head -1 "$work/r/log.csv" | grep -q "^t,x,y,yaw,vx,vy,yaw_rate,ax,ay,s,e_y,e_psi," || fail "log header"
head -1 "$work/r/horizon.csv" | grep -qx "t,node,x,y,left_x,left_y,right_x,right_y" || fail "horizon header"
grep -q '"solver": "rti"' "$summary" || fail "not the RTI: $(cat "$summary")"
head -1 "$work/r/log.csv" | grep -q ",feedback_ms,learn_ms,latency_ms,prepare_ms$" || fail "log lacks feedback_ms, learn_ms, latency_ms"
grep -q '"latency": "zero"' "$summary" || fail "the default latency is not zero: $(cat "$summary")"

# The controller's compute time charged to the plant: the summary says what the plant saw.
expect 0 "latency measured, skipped ticks 0" -- "$kart" race --track "$root/tracks/indoor180.csv" \
  --laps 1 --latency measured --out "$work/m"
grep -q '"latency": "measured"' "$work/m/summary.json" || fail "not measured"
/usr/bin/python3 - "$work/m/summary.json" <<'PY' || fail "measured latency figures: $(cat "$work/m/summary.json")"
import json, sys
s = json.load(open(sys.argv[1]))
l = s["latency_ms"]
assert 0 < l["p50"] <= l["p99"] <= l["max"], l
assert s["skipped_ticks"] == 0 and s["laps_completed"] == 1, s
PY
expect 0 "latency fixed, skipped ticks" -- "$kart" race --track "$root/tracks/indoor180.csv" \
  --laps 1 --latency 0.01 --out "$work/f"
grep -q '"p99": 10.0' "$work/f/summary.json" || fail "a fixed 10 ms latency: $(cat "$work/f/summary.json")"

# Ipopt on the same lap.
expect 0 "race: indoor180, nominal, ipopt, 1/1 laps" -- "$kart" race --track "$root/tracks/indoor180.csv" --solver ipopt --laps 1 --out "$work/i"
grep -q '"max_track_violation_m": 0.0' "$work/i/summary.json" || fail "Ipopt left the track"
grep -q '"solver": "ipopt"' "$work/i/summary.json" || fail "not Ipopt"

# The LbNMPC (the shipped GP) on the RTI, two laps: every step its own, from the launch's
# warm-up on. With a full first SQP step a lap-2 step reached a tail with s_dot -> 0 and
# went to the Ipopt rescue (2026-12-14); nothing is rescued, backed up or failed now.
expect 0 "race: indoor180, gp, rti, 2/2 laps" -- "$kart" race --track "$root/tracks/indoor180.csv" \
  --controller gp --gp "$root/models/gp/indoor180.json" --laps 2 --out "$work/g"
for clean in '"rescues": 0' '"solver_failures": 0' '"backups": 0' '"max_track_violation_m": 0.0'; do
  grep -q "$clean" "$work/g/summary.json" || fail "GP race not clean ($clean): $(cat "$work/g/summary.json")"
done

# The LbNMPC learning while it drives: the summary counts what the dictionaries gained.
"$kart" race --track "$root/tracks/indoor180.csv" --controller gp \
  --gp "$root/models/gp/indoor180.json" --adapt --laps 1 --out "$work/a" >/dev/null
grep -q '"points_added"' "$work/a/summary.json" || fail "no online figures: $(cat "$work/a/summary.json")"
grep -q '"online": null' "$work/g/summary.json" || fail "a fixed GP reports online figures"

# Bad input: exit 2, one line.
expect 2 "controller.*nominal" -- "$kart" race --track "$root/tracks/indoor180.csv" --controller physics --out "$work/x"
expect 2 "solver" -- "$kart" race --track "$root/tracks/indoor180.csv" --solver qp --out "$work/x"
printf 'solver: fast\n' >"$work/solver.yaml"
expect 2 "solver.yaml.*solver.*rti or ipopt" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/solver.yaml" --out "$work/x"
printf 'gp:\n  mode: full\n' >"$work/mode.yaml"
expect 2 "mode.yaml:2.*gp.mode.*must be nn or sod, not 'full'" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/mode.yaml" --out "$work/x"
expect 2 "gp-mode.*nn or sod" -- "$kart" race --track "$root/tracks/indoor180.csv" --gp-mode full --out "$work/x"
printf 'rti:\n  iterations: 0\n' >"$work/rti.yaml"
expect 2 "rti.yaml.*iterations" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/rti.yaml" --out "$work/x"
expect 2 "laps" -- "$kart" race --track "$root/tracks/indoor180.csv" --laps 0 --out "$work/x"
expect 2 "^kart: error: --latency: must be zero, measured or a number of seconds >= 0, not 'soon'$" -- "$kart" race --track "$root/tracks/indoor180.csv" --latency soon --out "$work/x"
expect 2 "--latency.*not '-1'" -- "$kart" race --track "$root/tracks/indoor180.csv" --latency -1 --out "$work/x"
expect 2 "cpu-scale" -- "$kart" race --track "$root/tracks/indoor180.csv" --latency measured --cpu-scale 0 --out "$work/x"
expect 2 "cannot open" -- "$kart" race --track "$work/none.csv" --out "$work/x"
printf 'ocp:\n  horizon: 3\n' >"$work/bad.yaml"
expect 2 "bad.yaml:2.*ocp.horizon" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/bad.yaml" --out "$work/x"
printf 'nmpc:\n  control_period_s: 0.0505\n' >"$work/period.yaml"
expect 2 "period.yaml.*control_period_s" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/period.yaml" --out "$work/x"

# A plant that changes mid-race: the sim log says when, the summary too; bad schedules exit 2.
printf 'max_seconds_per_lap: 6\nsim:\n  mismatch_schedule:\n    - {from_s: 4.0, mismatch: {tyre_front_peak_scale: 0.85}}\n' >"$work/switch.yaml"
"$kart" race --track "$root/tracks/indoor180.csv" --config "$work/switch.yaml" --laps 1 \
  --out "$work/s" >/dev/null
grep -q '"phase": 1' "$work/s/summary.json" || fail "no plant switch in the summary"
awk -F, 'NR > 1 && $1 < 3.99 && $NF != 0 {bad = 1} NR > 1 && $1 > 4.01 && $NF != 1 {bad = 1}
  END {exit bad}' "$work/s/sim_log.csv" || fail "the plant did not switch at 4 s"
printf 'sim:\n  mismatch_schedule:\n    - {from_s: 10, ramp_s: 5}\n    - {from_s: 12}\n' >"$work/overlap.yaml"
expect 2 "overlap.yaml.*mismatch_schedule\\[1\\].from_s.*overlaps" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/overlap.yaml" --out "$work/x"
printf 'sim:\n  mismatch_schedule:\n    - {from_s: -1}\n' >"$work/negative.yaml"
expect 2 "negative.yaml.*mismatch_schedule\\[0\\].from_s" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/negative.yaml" --out "$work/x"
printf 'sim:\n  mismatch_schedule:\n    - {from_s: 5, grip: 0.8}\n' >"$work/unknown.yaml"
expect 2 "unknown.yaml:3.*mismatch_schedule\\[0\\].grip.*unknown key" -- "$kart" race --track "$root/tracks/indoor180.csv" --config "$work/unknown.yaml" --out "$work/x"
printf 'gp:\n  online: {enabled: true}\n  mode: sod\n' >"$work/online.yaml"
expect 2 "online.yaml.*online.enabled.*nn" -- "$kart" race --track "$root/tracks/indoor180.csv" --controller gp --gp "$root/models/gp/indoor180.json" --config "$work/online.yaml" --out "$work/x"

finish "kart race"
