#!/usr/bin/env bash
# A SIGKILL at any moment loses nothing: for kart race, kart train, kart learn and kart
# campaign, with a previous result in place, a run is killed at 20 moments drawn at random
# (the same draw every time: RANDOM is seeded); after each kill the output is the previous
# result or the new one, whole (its files agree with each other), and the next run into the
# same place completes.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

track="$root/tracks/indoor180.csv"
cd "$work" || exit 1
RANDOM=2026
kills=20

# killed_after MAX_SECONDS CMD...: runs CMD and SIGKILLs it after a random time in
# [0, MAX_SECONDS) (if it is still running then).
killed_after() {
  local max=$1
  shift
  "$@" >>killed.log 2>&1 &
  local pid=$!
  sleep "$(awk -v r="$RANDOM" -v m="$max" 'BEGIN { printf "%.3f", r / 32768 * m }')"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

# whole_race DIR: the run's summary and logs are of one race.
whole_race() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, json, os, sys
d = sys.argv[1]
s = json.load(open(f"{d}/summary.json"))
with open(f"{d}/log.csv") as f:
    rows = list(csv.DictReader(f))
assert s["laps_requested"] in (1, 2), s["laps_requested"]
# The log ends where the summary's laps do (the race stops at its last lap).
end = float(rows[-1]["t"])
assert abs(end - sum(s["lap_times_s"])) < 1.0, (end, s["lap_times_s"])
for name in ("horizon.csv", "sim_log.csv", "track.csv", "race_config.yaml", ".kart-output"):
    assert os.path.exists(f"{d}/{name}"), name
PY
}

# whole_model DIR: the model and its report are of one training.
whole_model() {
  /usr/bin/python3 - "$1" "$2" "$3" <<'PY'
import json, sys
d, a, b = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
model = json.load(open(f"{d}/model.json"))
report = json.load(open(f"{d}/train_report.json"))
n = model["training"]["samples"]
assert n in (a, b), n
assert report["train_samples"] == n, (report["train_samples"], n)
assert open(f"{d}/train_report.md").read().count(f"trained on {n} ") == 1
PY
}

# whole_learning DIR: the result's tables, model and report are of one set of rounds.
whole_learning() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/rounds.csv")))
last = int(rows[-1]["round"])
assert [int(r["round"]) for r in rows] == list(range(last + 1)), rows
table = [l for l in open(f"{d}/rounds.md") if l.startswith("| ") and l[2].isdigit()]
assert len(table) == len(rows), (len(table), len(rows))
assert json.load(open(f"{d}/model.json")) == json.load(open(f"{d}/round_{last}/gp/model.json"))
assert json.load(open(f"{d}/train_report.json")) == json.load(open(f"{d}/round_{last}/gp/train_report.json"))
PY
}

# whole_campaign DIR: table.csv and table.md are of one moment of the campaign.
whole_campaign() {
  /usr/bin/python3 - "$1" <<'PY'
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(f"{d}/table.csv")))
md = [l for l in open(f"{d}/table.md") if l.startswith("| 0")]
assert len(rows) == 4 == len(md), (len(rows), len(md))
for row, line in zip(rows, md):
    assert f"| {row['status']} |" in line, (row["status"], line)
PY
}

# kart race: laps alternate between 1 and 2, so that the previous and the new differ.
"$kart" race --track "$track" --laps 1 --out r >/dev/null 2>&1 || fail "the first race failed"
for i in $(seq "$kills"); do
  killed_after 2.5 "$kart" race --track "$track" --laps $((1 + i % 2)) --out r
  whole_race r || fail "race: kill $i left r not whole"
done
"$kart" race --track "$track" --laps 2 --out r >/dev/null 2>&1 || fail "race: the run after the kills failed"
whole_race r || fail "race: the last run is not whole"
ls -a | grep -q "r\.kart-" && fail "race: leftovers after the last run: $(ls -a | grep 'r\.kart-')"

# kart train: data sets of one and two laps alternate.
"$kart" collect --track "$track" --laps 1 --seed 1 --out one >/dev/null 2>&1 || fail "collect one"
"$kart" collect --track "$track" --laps 2 --seed 2 --out two >/dev/null 2>&1 || fail "collect two"
n1=$(($(wc -l <one/dataset.csv) - 1))
n2=$(($(wc -l <two/dataset.csv) - 1))
"$kart" train --data one/dataset.csv --out gp/model.json >/dev/null 2>&1 || fail "the first training failed"
for i in $(seq "$kills"); do
  data=one
  [ $((i % 2)) -eq 1 ] && data=two
  killed_after 6 "$kart" train --data "$data/dataset.csv" --out gp/model.json
  whole_model gp "$n1" "$n2" || fail "train: kill $i left gp not whole"
done
"$kart" train --data two/dataset.csv --out gp/model.json >/dev/null 2>&1 || fail "train: the run after the kills failed"
whole_model gp "$n1" "$n2" || fail "train: the last run is not whole"

# kart learn: round 0 in place, then three more rounds, killed and resumed.
cat >learn.yaml <<'EOF'
collect_laps: 1
laps: 1
learning: {round_laps: 1}
train: {training: {max_points: 300, max_iterations: 40}}
EOF
learn() { "$kart" learn --track "$track" --out L --config learn.yaml --no-figure "$@"; }
learn --rounds 0 >/dev/null 2>&1 || fail "the first learning run failed"
for i in $(seq "$kills"); do
  killed_after 4 learn --rounds 3
  whole_learning L || fail "learn: kill $i left L's result not whole"
done
learn --rounds 3 >learn.log 2>&1 || fail "learn: the run after the kills failed: $(cat learn.log)"
whole_learning L || fail "learn: the last run is not whole"
[ "$(($(wc -l <L/rounds.csv) - 1))" = 4 ] || fail "learn: the last run has not four rounds"

# kart campaign: four one-lap races, killed and resumed.
cat >camp.yaml <<EOF
name: kills
base: {track: $track, laps: 1}
sweep: {race.sim.sensors.seed: [1, 2, 3, 4]}
EOF
"$kart" campaign --config camp.yaml --out C --no-figures >/dev/null 2>&1 || fail "the first campaign failed"
sed -i 's/\[1, 2, 3, 4\]/[5, 6, 7, 8]/' camp.yaml
for i in $(seq "$kills"); do
  killed_after 3 "$kart" campaign --config camp.yaml --out C --no-figures
  whole_campaign C || fail "campaign: kill $i left C's table not whole"
done
"$kart" campaign --config camp.yaml --out C >camp.log 2>&1 || fail "campaign: the run after the kills failed: $(cat camp.log)"
whole_campaign C || fail "campaign: the last run is not whole"
[ "$(grep -c ',ok,' C/table.csv)" = 4 ] || grep -q "4/4 runs done" camp.log || fail "campaign: not all runs done: $(cat camp.log)"

finish kills
