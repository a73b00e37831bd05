#!/usr/bin/env bash
# End-to-end test of `kart track info` and `kart track raceline`: exit status 0 with the
# expected output on good input, 2 with one clear line on bad input.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

expect 0 "length +1[78][0-9]\.[0-9]+ m" -- "$kart" track info --track "$root/tracks/indoor180.csv"
expect 0 '"length_m"' -- "$kart" track info --track "$root/tracks/technical.csv" --json

# Bad input: exit 2 and one line naming the file and line.
printf '# x_m,y_m,w_tr_right_m,w_tr_left_m\n0,0,1,1\n10,0,1\n10,10,1,1\n0,10,1,1\n' >"$work/bad.csv"
expect 2 "bad.csv:3: expected 4 columns" -- "$kart" track info --track "$work/bad.csv"
lines=$("$kart" track info --track "$work/bad.csv" 2>&1 | wc -l)
[ "$lines" -eq 1 ] || fail "bad input printed $lines lines, expected 1"
expect 2 "cannot open" -- "$kart" track info --track "$work/missing.csv"
expect 2 "^kart: error: --track: is required$" -- "$kart" track info
expect 2 "error" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" --out "$work/r.csv" --step -1
expect 2 "error" -- "$kart" no-such-command

# The race line is written, starts with its header and loads as a track-like path.
expect 0 "ratio 0\.[0-9]+" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" --out "$work/r.csv"
head -1 "$work/r.csv" | grep -qx "# x_m,y_m" || fail "race line header: $(head -1 "$work/r.csv")"
[ "$(wc -l <"$work/r.csv")" -gt 100 ] || fail "race line too short"
expect 0 "mean lateral distance 0\.0+ m" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" \
  --out "$work/r2.csv" --compare "$work/r.csv"
# Settings from a YAML config; unknown keys are refused by name with the file and line.
printf 'step_m: 2.0\nmargin_m: 1.2\n' >"$work/line.yaml"
expect 0 "iterations" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" --out "$work/r3.csv" \
  --config "$work/line.yaml"
[ "$(grep -vc '^#' "$work/r3.csv")" -eq 90 ] || fail "step_m from the config was not used: $(wc -l <"$work/r3.csv")"
printf 'step_m: 2.0\nmargn_m: 1.2\n' >"$work/typo.yaml"
expect 2 "typo.yaml:2: margn_m: unknown key" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" \
  --out "$work/r4.csv" --config "$work/typo.yaml"
expect 2 "cannot write" -- "$kart" track raceline --track "$root/tracks/indoor180.csv" --out "$work/no/dir/r.csv"

finish "kart track"
