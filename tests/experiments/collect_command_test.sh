#!/usr/bin/env bash
# End-to-end test of `kart collect`: one lap of indoor180 gives a data set with the GP's
# inputs and targets, the truth beside them, and a summary with the pipeline's error.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

expect 0 "collect: indoor180, 1/1 laps" -- "$kart" collect --track "$root/tracks/indoor180.csv" --laps 1 --seed 2 --out "$work/c"
header=$(head -1 "$work/c/dataset.csv")
for column in t vx vy yaw_rate acc_cmd steer tv dvy dyaw_rate true_dvy true_dyaw_rate s e_y e_psi; do
  echo "$header" | tr ',' '\n' | grep -qx "$column" || fail "dataset lacks $column: $header"
done
rows=$(($(wc -l <"$work/c/dataset.csv") - 1))
[ "$rows" -gt 500 ] || fail "only $rows samples for a lap at 20 Hz"
grep -q '"target_rmse"' "$work/c/summary.json" || fail "summary lacks target_rmse"
grep -q '"noise_free"' "$work/c/summary.json" || fail "summary lacks the noise-free pipeline"
grep -q '"crashed": false' "$work/c/summary.json" || fail "crashed: $(cat "$work/c/summary.json")"

expect 2 "laps" -- "$kart" collect --track "$root/tracks/indoor180.csv" --laps 0 --out "$work/x"
printf 'perturbation:\n  steer: 1\n' >"$work/bad.yaml"
expect 2 "bad.yaml:2.*perturbation.steer" -- "$kart" collect --track "$root/tracks/indoor180.csv" --config "$work/bad.yaml" --out "$work/x"

finish "kart collect"
