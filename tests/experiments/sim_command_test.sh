#!/usr/bin/env bash
# End-to-end test of `kart sim`: the shipped manoeuvres run and write their files; the same
# seed gives the same log; bad input exits 2 with one line naming the file, line and field.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

manoeuvres=$root/experiments/manoeuvres
expect 0 "sim: running after 18 s" -- "$kart" sim --commands "$manoeuvres/straight_acceleration.csv" --out "$work/a"
for file in log.csv summary.json sim_config.yaml; do
  [ -s "$work/a/$file" ] || fail "missing $work/a/$file"
done
header=$(head -1 "$work/a/log.csv")
echo "$header" | grep -q "^t,x,y,yaw,vx,vy,yaw_rate,ax,ay," || fail "log header: $header"
for column in fz_front fz_rear_left fz_rear_right alpha_front alpha_rear_left alpha_rear_right; do
  echo "$header" | grep -q "$column" || fail "log lacks $column"
done
rows=$(($(wc -l <"$work/a/log.csv") - 1))
[ "$rows" -eq 1801 ] || fail "log has $rows rows, expected 1801 (18 s at 100 Hz)"
grep -q '"status": "running"' "$work/a/summary.json" || fail "summary status"
grep -q '"track": null' "$work/a/summary.json" || fail "summary track"

# The written config reads back, and gives the same log; so does a second run.
expect 0 "sim: running" -- "$kart" sim --commands "$manoeuvres/straight_acceleration.csv" --out "$work/b" --config "$work/a/sim_config.yaml"
cmp -s "$work/a/log.csv" "$work/b/log.csv" || fail "same config and seed gave different logs"

# On a track, driving straight on leaves it: a status, not a crash.
expect 0 "sim: off_track" -- "$kart" sim --track "$root/tracks/indoor180.csv" --commands "$manoeuvres/straight_acceleration.csv" --out "$work/t"
grep -q '"track": "indoor180"' "$work/t/summary.json" || fail "summary names the track"

# Bad input: exit 2, one line, naming file, line and field.
printf 't,acc_cmd,beta,tv\n0,1,0,0\n2,0,0.1,0\n1,0,0,0\n' >"$work/back.csv"
expect 2 "back.csv:4: t: times must increase" -- "$kart" sim --commands "$work/back.csv" --out "$work/x"
printf 't,acc_cmd,beta\n0,1,0\n' >"$work/short.csv"
expect 2 "short.csv.*tv" -- "$kart" sim --commands "$work/short.csv" --out "$work/x"
printf 'sensors:\n  imu:\n    rate_hz: 300\n' >"$work/rate.yaml"
expect 2 "rate.yaml.*sensors.imu.rate_hz.*divide" -- "$kart" sim --commands "$manoeuvres/step_steer.csv" --out "$work/x" --config "$work/rate.yaml"
printf 'tyre:\n  grip: 2\n' >"$work/unknown.yaml"
expect 2 "unknown.yaml:2.*tyre.grip" -- "$kart" sim --commands "$manoeuvres/step_steer.csv" --out "$work/x" --config "$work/unknown.yaml"
lines=$("$kart" sim --commands "$work/back.csv" --out "$work/x" 2>&1 | wc -l)
[ "$lines" -eq 1 ] || fail "bad input printed $lines lines, expected 1"
expect 2 "^kart: error: --commands: is required$" -- "$kart" sim --out "$work/x"

finish "kart sim"
