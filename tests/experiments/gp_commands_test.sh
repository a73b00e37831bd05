#!/usr/bin/env bash
# End-to-end test of `kart train` and `kart gp predict` on a synthetic data set: the model
# file and reports are written, the GP beats the nominal model on data the nominal model
# does not describe, predictions come in both modes, and bad input exits 2.
set -u
source "$(dirname "$0")/cli_test_lib.sh"

# 400 samples of smooth "accelerations" over the GP's six inputs.
make_data() {
  awk -v seed="$1" 'BEGIN {
    srand(seed);
    print "t,vx,vy,yaw_rate,acc_cmd,steer,tv,dvy,dyaw_rate";
    for (i = 0; i < 400; i++) {
      vx = 3 + 9 * rand(); vy = rand() - 0.5; r = 2 * rand() - 1;
      a = 4 * rand() - 2; b = rand() - 0.5; tv = 2 * rand() - 1;
      dvy = 3 * sin(2 * b) - vx * r + 0.5 * vy;
      dyaw = 4 * b * vx / 5 - 2 * r + 0.8 * tv;
      printf "%d,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", i, vx, vy, r, a, b, tv, dvy, dyaw;
    }
  }'
}
make_data 1 >"$work/train.csv"
make_data 2 >"$work/val.csv"

expect 0 "GP, SoD" -- "$kart" train --data "$work/train.csv" --validation "$work/val.csv" --out "$work/m/model.json"
for file in model.json train_report.json train_report.md; do
  [ -s "$work/m/$file" ] || fail "missing $work/m/$file"
done
grep -q '"format": "kart-gp/1"' "$work/m/model.json" || fail "model format tag"
for key in rmse nominal sod nn sod_size train_seconds; do
  grep -q "\"$key\"" "$work/m/train_report.json" || fail "report lacks $key"
done

python3 - "$work/m/train_report.json" <<'PY' || fail "the GP does not beat the nominal model"
import json, sys
r = json.load(open(sys.argv[1]))["rmse"]
for out in ("dvy", "dyaw_rate"):
    assert r["sod"][out] < 0.5 * r["nominal"][out], (out, r)
    assert r["nn"][out] < 0.5 * r["nominal"][out], (out, r)
PY

for mode in sod nn; do
  expect 0 "gp predict: 400 rows" -- "$kart" gp predict --model "$work/m/model.json" --inputs "$work/val.csv" --out "$work/p_$mode.csv" --mode "$mode"
  head -1 "$work/p_$mode.csv" | grep -qx "dvy_mean,dvy_std,dyaw_rate_mean,dyaw_rate_std" || fail "predict header ($mode)"
  rows=$(($(wc -l <"$work/p_$mode.csv") - 1))
  [ "$rows" -eq 400 ] || fail "predict gave $rows rows ($mode)"
done

# The grey box: the GPs learn the nominal model's residual, and the sum predicts as well
# as the black box on these data (which the nominal model does not describe).
printf 'prior: nominal\n' >"$work/grey.yaml"
expect 0 "nominal \+ GP, SoD" -- "$kart" train --data "$work/train.csv" --validation "$work/val.csv" --config "$work/grey.yaml" --out "$work/g/model.json"
grep -q '"prior": "nominal"' "$work/g/model.json" || fail "the grey-box model does not say its prior"
grep -q '"prior": "zero"' "$work/m/model.json" || fail "the black-box model does not say its prior"
python3 - "$work/g/train_report.json" <<'PY' || fail "the grey box does not beat the nominal model"
import json, sys
r = json.load(open(sys.argv[1]))["rmse"]
for out in ("dvy", "dyaw_rate"):
    assert r["sod"][out] < 0.5 * r["nominal"][out], (out, r)
PY
expect 0 "gp predict: 400 rows" -- "$kart" gp predict --model "$work/g/model.json" --inputs "$work/val.csv" --out "$work/p_grey.csv"
python3 - "$work/p_grey.csv" "$work/p_sod.csv" <<'PY' || fail "grey-box and black-box predictions disagree"
import csv, sys
grey = [float(r["dvy_mean"]) for r in csv.DictReader(open(sys.argv[1]))]
black = [float(r["dvy_mean"]) for r in csv.DictReader(open(sys.argv[2]))]
err = (sum((g - b) ** 2 for g, b in zip(grey, black)) / len(grey)) ** 0.5
assert err < 0.5, err  # both near the same function (dvy's spread is about 4 m/s^2)
PY
printf 'prior: physics\n' >"$work/badprior.yaml"
expect 2 "prior.*zero or nominal" -- "$kart" train --data "$work/train.csv" --config "$work/badprior.yaml" --out "$work/x/model.json"

# Bad input: one clear line, exit 2.
sed 's/"kart-gp\/1"/"kart-gp\/9"/' "$work/m/model.json" >"$work/bad.json"
expect 2 "bad.json: format: must be \"kart-gp/1\"" -- "$kart" gp predict --model "$work/bad.json" --inputs "$work/val.csv" --out "$work/p.csv"
cut -d, -f1-6 "$work/val.csv" >"$work/short.csv"
expect 2 "short.csv.*tv" -- "$kart" gp predict --model "$work/m/model.json" --inputs "$work/short.csv" --out "$work/p.csv"
expect 2 "short.csv: tv: no such column" -- "$kart" train --data "$work/short.csv" --out "$work/x/model.json"
expect 2 "mode" -- "$kart" gp predict --model "$work/m/model.json" --inputs "$work/val.csv" --out "$work/p.csv" --mode full

finish "kart train / gp predict"
