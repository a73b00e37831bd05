#!/usr/bin/env bash
# End-to-end test of `kart report`: two tiny race runs (one lap each) give every figure and
# table the report names, the tables list both runs, a GP fit figure comes with a model and
# a data set, and bad input exits 2 with one line naming the file.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

track="$root/tracks/indoor180.csv"
expect 0 "race: indoor180, nominal, rti, 1/1" -- "$kart" race --track "$track" --laps 1 --out "$work/a"
expect 0 "race: indoor180, nominal, ipopt, 1/1" -- "$kart" race --track "$track" --laps 1 --solver ipopt --out "$work/b"
expect 0 "report: 2 runs" -- "$kart" report --runs "$work/a" "$work/b" --labels "RTI" "Ipopt" --out "$work/r"
for figure in xy vx sideslip controls gg corner; do
  file "$work/r/$figure.png" | grep -q "PNG image data" || fail "$figure.png is not a PNG"
done
grep -q "| RTI | 1/1 |" "$work/r/runs.md" || fail "runs.md lacks the RTI run: $(cat "$work/r/runs.md")"
grep -q "| Ipopt | 1/1 |" "$work/r/runs.md" || fail "runs.md lacks the Ipopt run"
[ "$(wc -l <"$work/r/runs.csv")" = "3" ] || fail "runs.csv should have a header and two rows"
head -1 "$work/r/runs.csv" | grep -q "^run,label,laps,lap_times_s" || fail "runs.csv header"

# The GP fit on a one-lap data set, with the shipped model; a chosen corner.
expect 0 "collect: indoor180, 1/1 laps" -- "$kart" collect --track "$track" --laps 1 --out "$work/data"
expect 0 "gp_fit.png" -- "$kart" report --runs "$work/a" --out "$work/g" --corner 30 60 \
  --model "$root/models/gp/indoor180.json" --data "$work/data/dataset.csv"
file "$work/g/gp_fit.png" | grep -q "PNG image data" || fail "gp_fit.png is not a PNG"

# What learning removed of a plant change's error: per-lap figures of an adaptive and a
# fixed GP run whose plant changed in lap 2, against the hand-computed ratios.
for run in adaptive fixed; do cp -r "$work/a" "$work/$run"; done
python3 - "$work/adaptive/summary.json" "$work/fixed/summary.json" <<'PY' || fail "could not write the summaries"
import json, sys
def lap(n, phase, vy, yaw, count):
    return {"lap": n, "time_s": 30.0, "max_violation_m": 0.0, "plant_phase": phase,
            "one_step_rmse": {"predictions": count, "vy": vy, "yaw_rate": yaw}}
for path, online, laps in (
        (sys.argv[1], {"points_added": 1},
         [lap(1, 0, 0.01, 0.02, 100), lap(2, 1, 0.04, 0.08, 100), lap(3, 1, 0.03, 0.06, 100),
          lap(4, 1, 0.02, 0.03, 100), lap(5, 1, 0.02, 0.05, 300)]),
        (sys.argv[2], None,
         [lap(1, 0, 0.01, 0.02, 100), lap(2, 1, 0.05, 0.10, 100), lap(3, 1, 0.05, 0.10, 100),
          lap(4, 1, 0.05, 0.10, 100)])):
    summary = json.load(open(path))
    summary.update(controller="gp", gp_prior="nominal", online=online, laps=laps)
    json.dump(summary, open(path, "w"))
PY
expect 0 "laps.md" -- "$kart" report --runs "$work/adaptive" "$work/fixed" --labels adaptive fixed --out "$work/l"
# Adaptive, laps 4-5 pooled: vy 0.02, yaw rate sqrt((0.03^2 100 + 0.05^2 300) / 400) = 0.0458.
grep -q "adaptive: lap 2, then laps 4-5; fixed: lap 2, then laps 4-4" "$work/l/laps.md" ||
  fail "laps.md names the wrong laps: $(cat "$work/l/laps.md")"
grep -q "| adaptive | 0.0400 | 0.0200 | 0.50 | 0.40 | 0.0800 | 0.0458 | 0.57 | 0.46 |" "$work/l/laps.md" ||
  fail "laps.md's learning row: $(cat "$work/l/laps.md")"
grep -q "| fixed | 0.0500 | 0.0500 | 1.00 | 1.00 | 0.1000 | 0.1000 | 1.00 | 1.00 |" "$work/l/laps.md" ||
  fail "laps.md's fixed row: $(cat "$work/l/laps.md")"
if grep -q "plant's last change" "$work/r/laps.md"; then fail "a race on one plant has a learning table"; fi

# Bad input: exit 2, one line.
mkdir -p "$work/empty"
expect 2 "empty/summary.json: missing" -- "$kart" report --runs "$work/empty" --out "$work/x"
expect 2 "model and --data" -- "$kart" report --runs "$work/a" --out "$work/x" --model "$root/models/gp/indoor180.json"
expect 2 "labels" -- "$kart" report --runs "$work/a" "$work/b" --labels one --out "$work/x"
cp -r "$work/a" "$work/c"
sed -i '1s/,vx,/,speed,/' "$work/c/log.csv"
expect 2 "c/log.csv: vx: no such column" -- "$kart" report --runs "$work/c" --out "$work/x"

finish cli_report_command
