#!/usr/bin/env bash
# Bad input through every channel ends the same way: exit status 2 and exactly one line,
# "kart: error: SOURCE[:LINE]: FIELD: REASON", before any work is done. The channels: a
# command-line option, a YAML config (with the line of the key at fault), a CSV file (the
# row's line and the column), a JSON model file, and a directory where a file belongs. The
# cases are the absurd values that used to run away or pass silently.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

track="$root/tracks/indoor180.csv"
gp="$root/models/gp/indoor180.json"
cd "$work" || exit 1

# Command-line options: CLI11's messages rewritten, ranges printed short, NaN refused.
expect_error '--track: is required' -- "$kart" track info
expect_error '--margin: must be in \[0, 50\], not nan' -- \
  "$kart" track raceline --track "$track" --margin nan --out r.csv
expect_error '--step: must be in \[0\.2, 50\], not 1e-06' -- \
  "$kart" track raceline --track "$track" --step 1e-6 --out r.csv
expect_error '--laps: must be in \[1, 100\], not 101' -- \
  "$kart" race --track "$track" --laps 101 --out r
expect_error "--laps: expected an integer, not 'two'" -- "$kart" race --track "$track" --laps two --out r
expect_error '--duration: must be in \[0, 1000000\], not -1' -- \
  "$kart" render --run "$work" --duration -1 --out v.mp4
expect_error '--timeout: must be in \(0, 604800\], not nan' -- \
  "$kart" campaign --config c.yaml --out c --timeout nan
expect_error '--bogus: unexpected \(see --help\)' -- "$kart" race --track "$track" --out r --bogus
# A step the range allows, too fine for a 20 km track, is refused at the option.
awk 'BEGIN { print "x_m,y_m,w_tr_right_m,w_tr_left_m";
  for (i = 0; i < 2000; i++) printf "%.3f,%.3f,4,4\n", 3300 * cos(i * 3.14159265 / 1000),
    3300 * sin(i * 3.14159265 / 1000) }' >long.csv
expect_error '--step: 0\.2 m on a 20[0-9]{3} m track makes more than 100000 points' -- \
  "$kart" track raceline --track long.csv --step 0.2 --out r.csv
[ ! -e r ] && [ ! -e r.csv ] || fail "a refused command wrote its output"

# YAML: the line of the key at fault, nested keys dotted.
printf 'nmpc:\n  control_period_s: 0.05\nocp:\n  uniform_intervals: 100000\n' >intervals.yaml
expect_error 'intervals.yaml:4: ocp.uniform_intervals: must be in \[0, 500\], not 100000' -- \
  "$kart" race --track "$track" --config intervals.yaml --out r
printf 'sim:\n  physics_rate_hz: 1e12\n' >rate.yaml
expect_error 'rate.yaml:2: sim.physics_rate_hz: must be in \[100, 10000\], not 1000000000000' -- \
  "$kart" race --track "$track" --config rate.yaml --out r
printf 'line_offset_m: 50\n' >wide.yaml
expect_error 'wide.yaml:1: line_offset_m: 50 m moves the reference line off the track at s = [0-9]+ m' -- \
  "$kart" race --track "$track" --config wide.yaml --out r
printf 'randomisation:\n  grip_scale_min: 1.2\n  grip_scale_max: 0.9\n' >grip.yaml
expect_error 'grip.yaml:2: randomisation.grip_scale_min: must not be above grip_scale_max' -- \
  "$kart" collect --track "$track" --config grip.yaml --out r
printf 'nmpc:\n  control_period_s: 0.05\n  control_period_s: 0.1\n' >twice.yaml
expect_error 'twice.yaml:3: nmpc.control_period_s: given twice \(first on line 2\)' -- \
  "$kart" race --track "$track" --config twice.yaml --out r
printf 'a\001b: 3\n' >control.yaml
expect_error 'control.yaml:1: a\\x01b: unknown key .*' -- \
  "$kart" race --track "$track" --config control.yaml --out r
# A sweep of 10^10 runs is refused while planning, at the key that passes the bound.
{
  printf 'name: huge\nbase:\n  track: %s\n  laps: 1\nsweep:\n' "$track"
  for i in 0 1 2 3 4 5 6 7 8 9; do
    printf '  race.ocp.weights.w%d: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n' "$i"
  done
} >huge.yaml
expect_error 'huge.yaml:11: sweep.race.ocp.weights.w5: makes more than 100000 runs' -- \
  "$kart" campaign --config huge.yaml --out c
[ ! -e r ] && [ ! -e c ] || fail "a refused config left an output behind"

# CSV: the row's line and the column.
printf 'x_m,y_m,w_tr_right_m,w_tr_left_m\n0,0,2,2\n10,0,nan,2\n' >nan_track.csv
expect_error 'nan_track.csv:3: w_tr_right_m: .nan. is not a finite number' -- \
  "$kart" track info --track nan_track.csv
printf 'x_m,y_m,x_m,w_tr_left_m\n0,0,2,2\n' >duplicate.csv
expect_error "duplicate.csv:1: x_m: column given twice in the header" -- \
  "$kart" track info --track duplicate.csv
printf 'x_m,y_m,w_tr_left_m,w_tr_right_m\n0,0,2,2\n' >swapped.csv
expect_error "swapped.csv:1: w_tr_left_m: expected column 'w_tr_right_m' here" -- \
  "$kart" track info --track swapped.csv
# A data set is checked against physical bounds, not only for finite numbers: a target of
# 1e200 used to reach the optimiser and fail there.
data_header='vx,vy,yaw_rate,acc_cmd,steer,tv,dvy,dyaw_rate'
printf '%s\n5,0,0,0,0,0,1,0\n6,0,0,0,0,0,1e200,0\n' "$data_header" >huge_target.csv
expect_error 'huge_target.csv:3: dvy: must be in \[-1000, 1000\], not 1e\+200' -- \
  "$kart" train --data huge_target.csv --out m/m.json
printf '%s\n5,0,0,0,0,0,1,0\n6,0,0,0,9,0,1,0\n' "$data_header" >turned.csv
expect_error 'turned.csv:3: steer: must be in \[-3\.2, 3\.2\], not 9' -- \
  "$kart" train --data turned.csv --out m/m.json
[ ! -e m.json ] || fail "a refused data set was trained on"
printf 'vx,vy,yaw_rate,acc_cmd,steer,vx,tv\n5,0,0,0,0,6,0\n' >twice.csv
expect_error 'twice.csv:1: vx: column given twice in the header' -- \
  "$kart" gp predict --model "$gp" --inputs twice.csv --out p.csv

# JSON: the line of a syntax error; a number that overflows is an error, not infinity.
printf '{\n "format": "kart-gp/1",\n "inputs": [1,,2]\n}\n' >syntax.json
printf 'vx,vy,yaw_rate,acc_cmd,steer,tv\n5,0,0,0,0,0\n' >inputs.csv
expect_error 'syntax.json:3: not valid JSON: .*' -- \
  "$kart" gp predict --model syntax.json --inputs inputs.csv --out p.csv
sed '0,/"lengthscale[^[]*\[/s//&1e999, /' "$gp" >overflow.json
expect_error 'overflow.json: not valid JSON: .*number overflow.*' -- \
  "$kart" gp predict --model overflow.json --inputs inputs.csv --out p.csv
[ ! -e p.csv ] || fail "a refused model wrote predictions"

# A directory where a file belongs.
mkdir -p adir
expect_error 'adir: cannot open file: is a directory, not a file' -- \
  "$kart" race --track "$track" --config adir --out r
expect_error 'adir: cannot open track file: is a directory, not a file' -- \
  "$kart" track info --track adir
expect_error 'adir: cannot open file: is a directory, not a file' -- \
  "$kart" race --track "$track" --kart adir --out r
expect_error 'adir: cannot open file: is a directory, not a file' -- \
  "$kart" gp predict --model adir --inputs inputs.csv --out p.csv
expect_error 'missing.yaml: cannot open file: no such file' -- \
  "$kart" race --track "$track" --config missing.yaml --out r

finish bad_input
