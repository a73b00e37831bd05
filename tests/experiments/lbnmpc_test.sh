#!/usr/bin/env bash
# End-to-end test of the LbNMPC: one lap of indoor180 with the shipped GP
# (models/gp/indoor180.json: the main job's ten laps of data) inside the NMPC, and `kart
# compare` against a nominal lap. The GP lap is completed on the track, the summary and
# the log carry the one-step prediction error, and a model file that does not fit is
# refused. (Collecting and training are the collect and gp tests'; a GP of two laps of
# data is not enough to race on: it spins the kart in the first corner.)
set -u
source "$(dirname "$0")/cli_test_lib.sh"
track="$root/tracks/indoor180.csv"

model="$root/models/gp/indoor180.json"
expect 0 "race: indoor180, gp, rti, 1/1 laps" -- "$kart" race --track "$track" --controller gp --gp "$model" --laps 1 --out "$work/gp_race"
expect 0 "race: indoor180, nominal, rti, 1/1 laps" -- "$kart" race --track "$track" --laps 1 --out "$work/nominal_race"

python3 - "$work/gp_race/summary.json" "$work/nominal_race/summary.json" <<'PY' || fail "GP race summary"
import json, sys
gp, nominal = (json.load(open(p)) for p in sys.argv[1:3])
assert gp["controller"] == "gp" and gp["gp_mode"] == "nn", gp
assert gp["gp_prior"] == "zero" and nominal["gp_prior"] == "", (gp["gp_prior"], nominal["gp_prior"])
assert nominal["controller"] == "nominal", nominal
assert gp["laps_completed"] == 1 and not gp["crashed"], gp
assert gp["max_track_violation_m"] == 0.0, gp["max_track_violation_m"]
for run in (gp, nominal):
    r = run["one_step_rmse"]
    assert r["predictions"] > 500, r
    # A 50 ms prediction of a kart at up to 14 m/s: centimetres per second, not more.
    assert 0.0 < r["vy"] < 0.1 and 0.0 < r["yaw_rate"] < 0.3, r
# The bound: within 3 % of the nominal lap.
assert gp["lap_times_s"][0] < 1.03 * nominal["lap_times_s"][0], (gp["lap_times_s"], nominal["lap_times_s"])
PY
header=$(head -1 "$work/gp_race/log.csv")
echo "$header" | grep -q ",one_step_error_vy,one_step_error_yaw_rate,feedback_ms,learn_ms,latency_ms,prepare_ms$" || fail "log header: $header"
errors=$(awk -F, 'NR > 1 && $23 != "" { n++ } END { print n + 0 }' "$work/gp_race/log.csv")
[ "$errors" -gt 500 ] || fail "only $errors one-step errors in the log"

expect 0 "gp \(nn\).*\| 0\.000 \|" -- "$kart" compare --runs "$work/nominal_race" "$work/gp_race" --out "$work/compare.md"
[ -s "$work/compare.json" ] || fail "compare.json missing"
grep -q "26.80" "$work/compare.md" || fail "the paper's GP lap time is not beside ours"

# Bad input: exit 2, one line naming the file and the field.
sed 's/"acc_cmd"/"acc"/' "$model" >"$work/renamed.json"
expect 2 "renamed.json: inputs\[3\]: must be \"acc_cmd\"" -- "$kart" race --track "$track" --controller gp --gp "$work/renamed.json" --out "$work/x"
expect 2 "race options: gp_model: the gp controller needs a GP model file" -- "$kart" race --track "$track" --controller gp --out "$work/x"
expect 2 "gp-mode" -- "$kart" race --track "$track" --controller gp --gp "$model" --gp-mode full --out "$work/x"
printf 'gp:\n  t_nn_dvy: -3\n' >"$work/bad.yaml"
expect 2 "bad.yaml.*t_nn_dvy" -- "$kart" race --track "$track" --controller gp --gp "$model" --config "$work/bad.yaml" --out "$work/x"
printf 'tyre_front_peak_scale: 0.85\ncog_forward_shift: 0.1\n' >"$work/mismatch.yaml"
expect 2 "mismatch.yaml:2.*cog_forward_shift" -- "$kart" race --track "$track" --mismatch "$work/mismatch.yaml" --out "$work/x"
expect 2 "missing.*summary.json: cannot open" -- "$kart" compare --runs "$work/missing"
echo '{"controller": "gp"}' >"$work/x.json" && mkdir -p "$work/partial" && mv "$work/x.json" "$work/partial/summary.json"
expect 2 "summary.json: track: missing" -- "$kart" compare --runs "$work/partial"

finish "LbNMPC"
