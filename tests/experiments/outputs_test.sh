#!/usr/bin/env bash
# A run's output directory is written whole or not at all: a race killed (SIGKILL) while it
# runs leaves the previous run's directory as it was, and its temporary directory is removed
# by the next run; SIGTERM unwinds (exit 143, nothing left behind); a directory holding
# something else than a kart run is never replaced; a file in the way of --out is found
# before any work; nothing but a campaign's own runs writes inside a running campaign's
# directory; a full disk is an error that leaves nothing behind.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

track="$root/tracks/indoor180.csv"
cd "$work" || exit 1

# start_race DIR LAPS: starts a race into DIR in the background ($pid) and waits until its
# temporary directory exists.
start_race() {
  "$kart" race --track "$track" --laps "$2" --out "$1" >"$1.log" 2>&1 &
  pid=$!
  for _ in $(seq 400); do
    [ -d "$1.tmp.$pid" ] && break
    sleep 0.01
  done
}

expect 0 "1/1 laps" -- "$kart" race --track "$track" --laps 1 --out r
[ -f r/.kart-output ] || fail "the run directory lacks its marker"
before=$(md5sum <r/summary.json)

# SIGKILL in the middle: the previous run stays whole; the next run removes the leftover.
start_race r 3
[ -d "r.tmp.$pid" ] || fail "no temporary directory r.tmp.$pid while the race ran"
sleep 0.3
kill -KILL "$pid"
wait "$pid" 2>/dev/null
[ "$(md5sum <r/summary.json)" = "$before" ] || fail "a killed run changed the previous summary"
[ -d "r.tmp.$pid" ] || fail "SIGKILL should leave r.tmp.$pid for the next run to remove"
expect 0 "2/2 laps" -- "$kart" race --track "$track" --laps 2 --out r
[ ! -e "r.tmp.$pid" ] || fail "the next run left the stale r.tmp.$pid"
grep -q '"laps_completed": 2' r/summary.json || fail "the new run did not replace the old"
[ "$(ls -d r.* | grep -v '^r.log$')" = "" ] || fail "leftovers: $(ls -d r.*)"

# SIGTERM: the race unwinds, removes its temporary directory and keeps the previous run.
before=$(md5sum <r/summary.json)
start_race r 3
sleep 0.3
kill -TERM "$pid"
wait "$pid"
status=$?
[ "$status" -eq 143 ] || fail "SIGTERM: exit $status, expected 143: $(cat r.log)"
grep -q "^kart: interrupted by Terminated; nothing of this run was kept$" r.log ||
  fail "SIGTERM message: $(cat r.log)"
[ ! -e "r.tmp.$pid" ] || fail "SIGTERM left r.tmp.$pid"
[ "$(md5sum <r/summary.json)" = "$before" ] || fail "an interrupted run changed the previous one"

# Never replaced: a directory of other files; found before any work: a file in the way.
mkdir precious && touch precious/thesis.tex
expect_error '--out: precious exists and holds no earlier kart run \(no \.kart-output or summary\.json\): give a new directory' -- \
  "$kart" race --track "$track" --laps 1 --out precious
[ -f precious/thesis.tex ] || fail "a foreign directory was touched"
touch plain
expect_error '--out: plain is a file, not a directory' -- "$kart" race --track "$track" --out plain
expect_error "--out: plain/x lies under the file $work/plain" -- \
  "$kart" collect --track "$track" --out plain/x
expect_error '--out: plain is a file, not a directory' -- \
  "$kart" sim --commands "$root/experiments/manoeuvres/straight_acceleration.csv" --out plain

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

# A full disk (a 300 kB tmpfs, where the machine lets us mount one): exit 2, nothing left.
full="$work/full"
mkdir -p "$full"
if mount -t tmpfs -o size=300k tmpfs "$full" 2>/dev/null; then
  expect_error "$full/r\.tmp\.[0-9]+/[a-z_]+\.csv: write failed \(disk full\?\)" -- \
    "$kart" race --track "$track" --laps 1 --out "$full/r"
  [ -z "$(ls -A "$full")" ] || fail "a full disk left: $(ls -A "$full")"
  umount "$full"
else
  echo "full disk: skipped (no tmpfs can be mounted here)"
fi

finish outputs
