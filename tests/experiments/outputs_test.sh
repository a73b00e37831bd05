#!/usr/bin/env bash
# Nothing lost: every command writes only into a directory that is new, empty or marked as
# its own kind of output (never a user's folder, never inside another command's output), and
# its outputs appear whole or not at all. A race killed (SIGKILL) while it runs leaves the
# previous run as it was and its temporary is removed by the next run; SIGTERM unwinds (exit
# 143, nothing left behind) in every command, render and train included; only marked
# temporaries of dead processes are ever removed; a full disk is an error that leaves
# nothing behind; nothing but a campaign's own runs writes inside a running campaign.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

track="$root/tracks/indoor180.csv"
cd "$work" || exit 1

# start CMD... : starts a command in the background ($pid) with its output in bg.log.
start() {
  "$@" >bg.log 2>&1 &
  pid=$!
}
# wait_for PATH: waits (up to 20 s) until PATH exists.
wait_for() {
  for _ in $(seq 2000); do
    [ -e "$1" ] && return 0
    sleep 0.01
  done
  return 1
}
# interrupt SIGNAL: sends SIGNAL to the background command, checks that it ends within a
# second with 128 + the signal and the one line that says nothing was kept.
interrupt() {
  local number=$1 name=$2 status
  kill "-$number" "$pid"
  for _ in $(seq 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.01
  done
  kill -0 "$pid" 2>/dev/null && fail "SIG$number: still running a second later: $(cat bg.log)"
  wait "$pid"
  status=$?
  [ "$status" -eq $((128 + number)) ] || fail "SIG$number: exit $status: $(cat bg.log)"
  grep -q "^kart: interrupted by $name; nothing of this run was kept$" bg.log ||
    fail "SIG$number message: $(cat bg.log)"
}

expect 0 "1/1 laps" -- "$kart" race --track "$track" --laps 1 --out r
[ "$(head -1 r/.kart-output)" = "kart-output/1 race" ] || fail "the run's marker: $(cat r/.kart-output)"
before=$(md5sum <r/summary.json)

# SIGKILL in the middle: the previous run stays whole; the next run removes the leftover.
start "$kart" race --track "$track" --laps 3 --out r
wait_for "r.kart-tmp.$pid" || fail "no temporary directory r.kart-tmp.$pid while the race ran"
sleep 0.3
kill -KILL "$pid"
wait "$pid" 2>/dev/null
[ "$(md5sum <r/summary.json)" = "$before" ] || fail "a killed run changed the previous summary"
[ -f "r.kart-tmp.$pid/.kart-output" ] || fail "SIGKILL should leave the marked r.kart-tmp.$pid"
expect 0 "2/2 laps" -- "$kart" race --track "$track" --laps 2 --out r
[ ! -e "r.kart-tmp.$pid" ] || fail "the next run left the stale r.kart-tmp.$pid"
grep -q '"laps_completed": 2' r/summary.json || fail "the new run did not replace the old"
[ "$(ls -d r.* 2>/dev/null)" = "" ] || fail "leftovers: $(ls -d r.*)"

# SIGTERM and SIGINT: the race unwinds, removes its temporary and keeps the previous run.
before=$(md5sum <r/summary.json)
start "$kart" race --track "$track" --laps 3 --out r
wait_for "r.kart-tmp.$pid" && sleep 0.3
interrupt 15 Terminated
[ ! -e "r.kart-tmp.$pid" ] || fail "SIGTERM left r.kart-tmp.$pid"
[ "$(md5sum <r/summary.json)" = "$before" ] || fail "an interrupted run changed the previous one"

# Only marked temporaries of dead processes are removed: a user's r.tmp.N, r.old.N and an
# unmarked r.kart-tmp.N (N no process) stay.
dead=$(bash -c 'echo $$')
mkdir "r.tmp.$dead" "r.old.$dead" "r.kart-tmp.$dead" && touch "r.tmp.$dead/mine" "r.old.$dead/mine" "r.kart-tmp.$dead/mine"
expect 0 "1/1 laps" -- "$kart" race --track "$track" --laps 1 --out r
for d in "r.tmp.$dead" "r.old.$dead" "r.kart-tmp.$dead"; do
  [ -f "$d/mine" ] || fail "a user's $d was removed"
done
rm -r "r.tmp.$dead" "r.old.$dead" "r.kart-tmp.$dead"

# Never replaced or written into: a user's directory (a summary.json proves nothing), an
# output of another command, the inside of another command's output.
mkdir precious && touch precious/thesis.tex && echo '{}' >precious/summary.json
for command in "race --track $track --laps 1" "collect --track $track --laps 1" \
  "sim --commands $root/experiments/manoeuvres/straight_acceleration.csv"; do
  name=${command%% *}
  expect_error "--out: precious holds files that no kart $name wrote \(it has no \.kart-output\): give a new or empty directory" -- \
    "$kart" $command --out precious
done
printf 'track: %s\nlaps: 1\n' "$track" >exp.yaml
expect_error "--out: precious holds files that no kart experiment wrote \(it has no \.kart-output\): give a new or empty directory" -- \
  "$kart" experiment --config exp.yaml --out precious
printf 'collect_laps: 1\nlaps: 1\nlearning: {rounds: 0}\n' >learn.yaml
expect_error "--out: precious holds files that no kart learn wrote \(it has no \.kart-output\): give a new or empty directory" -- \
  "$kart" learn --track "$track" --config learn.yaml --out precious
printf 'base: {track: %s, laps: 1}\n' "$track" >camp.yaml
expect_error "--out: precious holds files that no kart campaign wrote \(it has no \.kart-output\): give a new or empty directory" -- \
  "$kart" campaign --config camp.yaml --out precious
expect_error "--out: precious holds files that no kart report wrote \(it has no \.kart-output\): give a new or empty directory" -- \
  "$kart" report --runs r --out precious
expect_error "--frames: precious holds files that no kart frames wrote \(it has no \.kart-output\): give a new or empty directory" -- \
  "$kart" render --run r --frames precious
expect_error "--out: \. holds files that no kart train wrote \(it has no \.kart-output\): give a new or empty directory \(the model's folder is written whole, with its reports: give the model a folder of its own, e.g\. gp/model\.json\)" -- \
  "$kart" train --data "$root/models/gp/indoor180.json" --out model.json
[ "$(ls -A precious | sort | tr '\n' ' ')" = "summary.json thesis.tex " ] || fail "a user's directory was touched: $(ls -A precious)"
expect_error "--out: r is the output of a kart race, not of a kart campaign: give a new or empty directory" -- \
  "$kart" campaign --config camp.yaml --out r
expect_error "--out: r is the output of a kart race, not of a kart report: give a new or empty directory" -- \
  "$kart" report --runs r --out r
expect_error "--out: r/figures lies inside $work/r, the output of a kart race, which its next run replaces: write outside it" -- \
  "$kart" report --runs r --out r/figures
expect_error "--out: r/again lies inside $work/r, the output of a kart race, which its next run replaces: write outside it" -- \
  "$kart" race --track "$track" --laps 1 --out r/again
expect_error "--out: r/laps.mp4 lies inside $work/r, the output of a kart race, which its next run replaces: write outside it" -- \
  "$kart" render --run r --out r/laps.mp4
expect_error "--out: r/compare.md lies inside $work/r, the output of a kart race, which its next run replaces: write outside it" -- \
  "$kart" compare --runs r --out r/compare.md
expect_error "--out: r/line.csv lies inside $work/r, the output of a kart race, which its next run replaces: write outside it" -- \
  "$kart" track raceline --track "$track" --out r/line.csv
[ ! -e r/figures ] && [ ! -e r/again ] && [ ! -e r/laps.mp4 ] || fail "a refused command wrote inside r"
[ "$(ls -d ./*.kart-tmp.* 2>/dev/null)" = "" ] || fail "a refusal left a temporary: $(ls -d ./*.kart-tmp.*)"

# Found before any work: a file in the way.
touch plain
expect_error '--out: plain is a file, not a directory' -- "$kart" race --track "$track" --out plain
expect_error "--out: plain/x lies under the file $work/plain" -- \
  "$kart" collect --track "$track" --out plain/x
expect_error '--out: plain is a file, not a directory' -- \
  "$kart" sim --commands "$root/experiments/manoeuvres/straight_acceleration.csv" --out plain

# kart train writes the model's folder whole: model and reports of one run, never mixed.
expect 0 "collect: indoor180, 2/2 laps" -- "$kart" collect --track "$track" --laps 2 --out data
printf 'training: {max_points: 200, max_iterations: 20}\n' >train.yaml
expect 0 "GP, SoD" -- "$kart" train --data data/dataset.csv --config train.yaml --out gp/model.json
[ "$(head -1 gp/.kart-output)" = "kart-output/1 train" ] || fail "train's marker"
model=$(md5sum <gp/model.json)
start "$kart" train --data data/dataset.csv --out gp/model.json  # the defaults: a few seconds
wait_for "gp.kart-tmp.$pid" && sleep 1
interrupt 2 Interrupt
[ "$(md5sum <gp/model.json)" = "$model" ] || fail "an interrupted training changed the model"
[ ! -e "gp.kart-tmp.$pid" ] || fail "SIGINT left gp.kart-tmp.$pid"

# kart report: whole or absent; a refusal leaves no directory.
expect 2 "model and --data" -- "$kart" report --runs r --out rep --model gp/model.json
[ ! -e rep ] || fail "a refused report left its directory"
expect 0 "report: 1 runs" -- "$kart" report --runs r --out rep
[ "$(head -1 rep/.kart-output)" = "kart-output/1 report" ] || fail "the report's marker"

# kart render: SIGTERM ends it within a second leaving no video; the frames are whole.
start "$kart" render --run r --out lap.mp4 --width 320 --height 180 --fps 10
wait_for bg.log && sleep 1
interrupt 15 Terminated
[ "$(ls -A | grep -c 'lap\.mp4')" = 0 ] || fail "an interrupted render left: $(ls -A | grep lap)"
expect 0 "render: 3 frames" -- "$kart" render --run r --frames png --start 5 --duration 0.2 --fps 10 --width 64 --height 48
[ "$(head -1 png/.kart-output)" = "kart-output/1 frames" ] || fail "the frames' marker"

# A running campaign's directory (its lock held) is out of bounds for everything else.
mkdir -p camp/runs/000
printf 'track: %s\nlaps: 1\n' "$track" >camp/runs/000/run.yaml
flock camp/.lock sleep 30 &
holder=$!
for _ in $(seq 100); do
  flock -n camp/.lock true 2>/dev/null || break
  sleep 0.05
done
expect_error "--out: camp/runs/000 lies in $work/camp, which a running kart campaign holds" -- \
  "$kart" experiment --config camp/runs/000/run.yaml --out camp/runs/000
expect_error "--out: camp/x lies in $work/camp, which a running kart campaign holds" -- \
  "$kart" race --track "$track" --out camp/x
kill "$holder"
wait "$holder" 2>/dev/null

# A full disk (a small tmpfs, where the machine lets us mount one): an error, nothing left.
full="$work/full"
mkdir -p "$full"
if mount -t tmpfs -o size=300k tmpfs "$full" 2>/dev/null; then
  expect_error "$full/r\.kart-tmp\.[0-9]+/[a-z_]+\.csv: write failed \(disk full\?\)" -- \
    "$kart" race --track "$track" --laps 1 --out "$full/r"
  [ -z "$(ls -A "$full")" ] || fail "a full disk left: $(ls -A "$full")"
  out=$("$kart" render --run r --out "$full/lap.mp4" --width 640 --height 360 --fps 10 2>&1)
  status=$?
  [ "$status" -ne 0 ] || fail "a render onto a full disk exited 0"
  [ -z "$(ls -A "$full")" ] || fail "a render onto a full disk left: $(ls -A "$full")"
  out=$("$kart" report --runs r --out "$full/rep" 2>&1)
  status=$?
  [ "$status" -eq 2 ] || fail "a report onto a full disk exited $status: $out"
  [ "$(printf '%s\n' "$out" | grep -c .)" -le 2 ] || fail "a report onto a full disk said more than a line or two: $out"
  printf '%s\n' "$out" | grep -q Traceback && fail "a report onto a full disk printed a traceback: $out"
  [ -z "$(ls -A "$full")" ] || fail "a report onto a full disk left: $(ls -A "$full")"
  umount "$full"
else
  echo "full disk: skipped (no tmpfs can be mounted here)"
fi

finish outputs
