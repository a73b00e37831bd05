#!/usr/bin/env bash
# End-to-end test of `kart learn` (iterative learning) on a small run: one lap of data per
# round, one lap raced. Each round trains on the data of every round so far; a run into the
# same directory resumes the complete rounds (also after a SIGKILL) and may add rounds; an
# experiment that collects learns the same way. Bad input exits 2 naming file and field.
set -u
source "$(dirname "$0")/cli_test_lib.sh"
track="$root/tracks/indoor180.csv"

cat >"$work/learn.yaml" <<'EOF'
collect_laps: 1
laps: 1
learning: {round_laps: 1}
train: {training: {max_points: 300, max_iterations: 40}}
EOF
learn() { "$kart" learn --track "$track" --out "$work/L" --config "$work/learn.yaml" "$@"; }

# Round 0 alone: the nominal driver's data, the model, its race, the references.
expect 0 "learn: round 0 \(nominal driver\): 1/1 laps collected" -- learn --rounds 0 --no-figure
for f in learn.yaml rounds.csv rounds.md model.json train_report.md round_0/round.json \
  round_0/data/dataset.csv round_0/gp/model.json round_0/race/summary.json \
  references/nominal/summary.json references/informed/summary.json; do
  [ -s "$work/L/$f" ] || fail "missing $f"
done
cp "$work/L/round_0/round.json" "$work/round_0.json"

# Two more rounds, resumed: round 0 is not run again. The run is killed once round 2 has
# collected (its data step is in place, its training is not), then started again: rounds 0
# and 1 are found complete, round 2's collection too, and round 2 trains and races.
learn --rounds 2 --no-figure >"$work/killed.log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "$work/L/round_2/data/dataset.csv" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.2
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
grep -q "round 0 found complete" "$work/killed.log" || fail "round 0 was run again: $(cat "$work/killed.log")"
grep -q "round 1 (gp driver)" "$work/killed.log" || fail "round 1 did not run: $(cat "$work/killed.log")"
[ -f "$work/L/round_2/round.json" ] && fail "round 2 was complete before the kill: the test raced it"
[ -e "$work/L/round_2/gp" ] && fail "round 2's model was in place before the kill: the test raced it"
learn --rounds 2 >"$work/resumed.log" 2>&1 || fail "the resumed run failed: $(cat "$work/resumed.log")"
grep -q "round 1 found complete" "$work/resumed.log" || fail "round 1 was run again: $(cat "$work/resumed.log")"
grep -q "round 2: data found complete" "$work/resumed.log" ||
  fail "round 2's data were collected again: $(cat "$work/resumed.log")"
ls -a "$work/L" "$work/L"/round_* | grep -q kart-tmp && fail "a killed step's temporary is left"
cmp -s "$work/round_0.json" "$work/L/round_0/round.json" || fail "round 0's record changed"
[ -s "$work/L/round_2/round.json" ] || fail "round 2 did not complete after the restart"
[ -s "$work/L/rounds.png" ] || fail "no figure"

# Aggregation: each round trains on the samples of every round so far.
/usr/bin/python3 - "$work/L" <<'PY' || fail "aggregation"
import csv, json, sys
base = sys.argv[1]
samples = 0
for k in range(3):
    with open(f"{base}/round_{k}/data/dataset.csv") as f:
        samples += sum(1 for _ in f) - 1
    record = json.load(open(f"{base}/round_{k}/round.json"))
    assert record["samples"] == samples, (k, record["samples"], samples)
    assert record["driver"] == ("nominal" if k == 0 else "gp"), record
    model = json.load(open(f"{base}/round_{k}/gp/model.json"))
    assert model["training"]["samples"] == samples, model["training"]
    # Later rounds keep round 0's hyperparameters and add data.
    assert model["training"]["hyperparameters"] == ("fitted" if k == 0 else "kept"), k
rows = list(csv.DictReader(open(f"{base}/rounds.csv")))
assert [r["round"] for r in rows] == ["0", "1", "2"], rows
assert all(float(r["nominal_flying_lap_s"]) > 0 and float(r["informed_flying_lap_s"]) > 0 for r in rows)
first = json.load(open(f"{base}/round_0/gp/model.json"))
last = json.load(open(f"{base}/round_2/gp/model.json"))
assert first["outputs"]["dvy"]["lengthscales"] == last["outputs"]["dvy"]["lengthscales"]
assert json.load(open(f"{base}/model.json")) == last
PY

# An experiment that collects learns the same way: its race and model are the last round's.
cat >"$work/experiment.yaml" <<EOF
track: $track
collect_laps: 1
laps: 1
race: {controller: gp}
learning: {rounds: 1, round_laps: 1}
train: {training: {max_points: 300, max_iterations: 40}}
EOF
expect 0 "learn: round 1 \(gp driver\)" -- "$kart" experiment --config "$work/experiment.yaml" --out "$work/E"
cmp -s "$work/E/race/summary.json" "$work/E/learning/round_1/race/summary.json" || fail "the experiment's race is not the last round's"
cmp -s "$work/E/gp/model.json" "$work/E/learning/round_1/gp/model.json" || fail "the experiment's model is not the last round's"
grep -q '"coverage"' "$work/E/race/summary.json" || fail "the race summary lacks the coverage"

# Bad input: exit 2, one line naming the file and the field.
expect 2 "^kart: error: --rounds: must be in \[0, 100\], not -1$" -- learn --rounds -1
printf 'learning: {rounds: 1, lap: 2}\n' >"$work/unknown.yaml"
expect 2 "unknown.yaml:1: learning.lap: unknown key" -- "$kart" learn --track "$track" --out "$work/x" --config "$work/unknown.yaml"
printf 'learning: {rounds: -1}\n' >"$work/negative.yaml"
expect 2 "negative.yaml:1: learning.rounds: must be in" -- "$kart" learn --track "$track" --out "$work/x" --config "$work/negative.yaml"
printf 'learning: {rounds: 5, round_laps: 3}\n' >"$work/budget.yaml"
expect 2 "budget.yaml: learning.data_lap_budget: .*25 laps of data" -- "$kart" learn --track "$track" --out "$work/x" --config "$work/budget.yaml"
printf 'collect_laps: 0\n' >"$work/none.yaml"
expect 2 "none.yaml:1: collect_laps" -- "$kart" learn --track "$track" --out "$work/x" --config "$work/none.yaml"
sed 's/^laps: 1/laps: 2/' "$work/learn.yaml" >"$work/other.yaml"
expect_error ".*/L: holds a learning run of other settings \(only learning.rounds may differ\): use another directory, or remove it" -- "$kart" learn --track "$track" --out "$work/L" --config "$work/other.yaml"
# The same track by another path is the same run; an edited track is not.
(cd "$root" && "$kart" learn --track ./tracks/indoor180.csv --out "$work/L" --config "$work/learn.yaml" --rounds 2 --no-figure) >"$work/same.log" 2>&1 ||
  fail "the same track by another path: $(cat "$work/same.log")"
grep -q "round 2 found complete" "$work/same.log" || fail "another path to the same track redid work: $(cat "$work/same.log")"
awk -F, '!done && $1 !~ /^#/ {$1 = $1 + 0.01; done = 1} {print}' OFS=, "$track" >"$work/edited.csv"
expect_error ".*/L: holds a learning run of other track file's contents: use another directory, or remove it" -- "$kart" learn --track "$work/edited.csv" --out "$work/L" --config "$work/learn.yaml" --rounds 2
# A step missing a file is not complete: it is made again.
rm "$work/L/round_1/data/dataset.csv"
expect 0 "learn: round 1 \(gp driver\)" -- learn --rounds 2 --no-figure
[ -s "$work/L/round_1/data/dataset.csv" ] || fail "round 1's data were not made again"
# Never into what is not a learning run's.
mkdir -p "$work/mine" && touch "$work/mine/notes.txt"
expect_error "--out: .*/mine holds files that no kart learn wrote \(it has no \.kart-output\): give a new or empty directory" -- "$kart" learn --track "$track" --out "$work/mine" --config "$work/learn.yaml"
[ "$(ls -A "$work/mine")" = notes.txt ] || fail "a foreign directory was touched: $(ls -A "$work/mine")"
touch "$work/file"
expect 2 "^kart: error: --out: .*/file is a file, not a directory$" -- "$kart" learn --track "$track" --out "$work/file" --config "$work/learn.yaml"

finish "kart learn"
