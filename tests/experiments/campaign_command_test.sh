#!/usr/bin/env bash
# End-to-end test of `kart campaign`: a tiny campaign (2 one-lap nominal races) runs on two
# workers into a table with figures; the same campaign killed (SIGKILL) in the middle of its
# second run and started again redoes only that run and ends with the same table; a run
# that times out or is killed is recorded as failed while the campaign goes on, and
# --retry-failed redoes it; a second campaign on a busy directory is refused; malformed
# configs exit 2 naming the file, line and key.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

cat >"$work/tiny.yaml" <<YAML
name: tiny
timeout_s: 300
base:
  track: $root/tracks/indoor180.csv
  laps: 1
sweep:
  race.ocp.weights.torque_vectoring: [0, 0.2]
YAML


expect 0 "campaign tiny: 2/2 runs done \(2 run now, 0 found" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/a" --jobs 2
[ "$(wc -l <"$work/a/table.csv")" = "3" ] || fail "table.csv should have a header and 2 rows"
head -1 "$work/a/table.csv" | grep -q "^run,race.ocp.weights.torque_vectoring,status,laps_completed," || fail "table.csv header: $(head -1 "$work/a/table.csv")"
grep -Eq "^000,0,ok,1/1,no,[0-9]" "$work/a/table.csv" || fail "run 000: $(cat "$work/a/table.csv")"
grep -Eq "^001,0.2,ok,1/1,no,[0-9]" "$work/a/table.csv" || fail "run 001: $(cat "$work/a/table.csv")"
grep -q "| 001 | 0.2 | ok | 1/1 |" "$work/a/table.md" || fail "table.md: $(cat "$work/a/table.md")"
file "$work/a/figures/race.ocp.weights.torque_vectoring.png" | grep -q "PNG image data" || fail "no figure"
for f in run.yaml log.txt result.json race/summary.json race/log.csv; do
  [ -s "$work/a/runs/001/$f" ] || fail "runs/001/$f missing"
done
grep -q "torque_vectoring: 0.2" "$work/a/runs/001/run.yaml" || fail "run.yaml lacks the swept value"
# Started again, nothing is redone.
expect 0 "0 run now, 2 found done" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/a"

# Killed in the middle of its second run (one worker), then resumed.
"$kart" campaign --config "$work/tiny.yaml" --out "$work/b" --jobs 1 >"$work/b.log" 2>&1 &
campaign=$!
for _ in $(seq 600); do
  [ -f "$work/b/runs/000/result.json" ] && [ -f "$work/b/runs/001/run.yaml" ] && break
  sleep 0.1
done
sleep 0.5
kill -KILL "$campaign"
wait "$campaign" 2>/dev/null
sleep 0.5
[ -f "$work/b/runs/000/result.json" ] || fail "run 000 was not finished before the kill: $(cat "$work/b.log")"
[ -f "$work/b/runs/001/result.json" ] && fail "run 001 finished before the kill; the test did not kill mid-run"
pgrep -f "kart experiment --config $work/b/" >/dev/null && fail "a run outlived its killed campaign"
grep -q "^001,0.2,pending," "$work/b/table.csv" || fail "table after the kill: $(cat "$work/b/table.csv")"
expect 0 "1 run now, 1 found done" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/b"
[ "$(deterministic "$work/a/table.csv")" = "$(deterministic "$work/b/table.csv")" ] ||
  fail "resumed table differs: $(deterministic "$work/a/table.csv") vs $(deterministic "$work/b/table.csv")"

# A run past its timeout fails, and so does a killed one; the campaign goes on (exit 1).
expect 1 "0 run\(s\) failed|2 run\(s\) failed" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/t" --timeout 0.5 --no-figures
grep -q "^000,0,failed,.*timed out after" "$work/t/table.csv" || fail "timeout not recorded: $(cat "$work/t/table.csv")"
grep -q "^001,0.2,failed,.*timed out after" "$work/t/table.csv" || fail "the campaign did not go on"
expect 1 "2 run\(s\) failed" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/t" --no-figures
expect 0 "2 run now" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/t" --retry-failed --no-figures
"$kart" campaign --config "$work/tiny.yaml" --out "$work/k" --jobs 1 --no-figures >"$work/k.log" 2>&1 &
campaign=$!
for _ in $(seq 600); do
  pkill -KILL -f "kart experiment --config $work/k/runs/000/" && break
  sleep 0.05
done
wait "$campaign"
[ $? -eq 1 ] || fail "a campaign with a killed run should exit 1: $(cat "$work/k.log")"
grep -q "^000,0,failed,.*killed by signal 9" "$work/k/table.csv" || fail "kill not recorded: $(cat "$work/k/table.csv")"
grep -q "^001,0.2,ok," "$work/k/table.csv" || fail "the campaign did not go on after a killed run"

# A second campaign on a directory in use is refused.
"$kart" campaign --config "$work/tiny.yaml" --out "$work/c" --jobs 1 --no-figures >/dev/null 2>&1 &
campaign=$!
for _ in $(seq 100); do [ -f "$work/c/.lock" ] && break; sleep 0.05; done
expect 2 "another kart campaign is running" -- "$kart" campaign --config "$work/tiny.yaml" --out "$work/c"
wait "$campaign"

# Malformed configs: exit 2, file, line and key, before anything runs.
printf 'base: {laps: 1}\nsweep:\n  race.gp.t_nn: [10, 20]\n' >"$work/key.yaml"
expect 2 "key.yaml:3: race.gp.t_nn: unknown key" -- "$kart" campaign --config "$work/key.yaml" --out "$work/x"
printf 'base: {laps: 1}\nsweeps: {laps: [1]}\n' >"$work/top.yaml"
expect 2 "top.yaml:2: sweeps: unknown key" -- "$kart" campaign --config "$work/top.yaml" --out "$work/x"
printf 'base:\n  laps: one\n' >"$work/value.yaml"
expect 2 "value.yaml:2: laps: expected an integer" -- "$kart" campaign --config "$work/value.yaml" --out "$work/x"
printf 'base: {track: %s/none.csv}\n' "$work" >"$work/track.yaml"
expect 2 "none.csv: cannot open" -- "$kart" campaign --config "$work/track.yaml" --out "$work/x"
printf 'base: {laps: 1\n' >"$work/yaml.yaml"
expect 2 "yaml.yaml:.*not valid YAML" -- "$kart" campaign --config "$work/yaml.yaml" --out "$work/x"
[ -e "$work/x" ] && fail "a malformed campaign wrote its directory"

# kart experiment on its own, and its bad input.
printf 'track: %s/tracks/indoor180.csv\nlaps: 1\nrace: {solver: rti}\n' "$root" >"$work/one.yaml"
expect 0 "experiment: raced 1/1 laps" -- "$kart" experiment --config "$work/one.yaml" --out "$work/one"
grep -q '"status": "ok"' "$work/one/result.json" || fail "experiment result.json"
printf 'laps: 1\ncollect_laps: 2\n' >"$work/collect.yaml"
expect 2 "collect.yaml: race.controller: must be gp when collect_laps > 0" -- "$kart" experiment --config "$work/collect.yaml" --out "$work/x"

finish "kart campaign"
