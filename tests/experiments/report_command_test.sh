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

# Bad input: exit 2, one line.
mkdir -p "$work/empty"
expect 2 "empty/summary.json: missing" -- "$kart" report --runs "$work/empty" --out "$work/x"
expect 2 "model and --data" -- "$kart" report --runs "$work/a" --out "$work/x" --model "$root/models/gp/indoor180.json"
expect 2 "labels" -- "$kart" report --runs "$work/a" "$work/b" --labels one --out "$work/x"
cp -r "$work/a" "$work/c"
sed -i '1s/,vx,/,speed,/' "$work/c/log.csv"
expect 2 "c/log.csv: vx: no such column" -- "$kart" report --runs "$work/c" --out "$work/x"

finish cli_report_command
