#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the main job (the README's first
# command). Today the main job describes the default track, computes its minimum-curvature
# reference line and runs the simulator's open-loop manoeuvres (straight-line acceleration,
# step steer, ramp steer), races three laps with the nominal NMPC, collects GP data and
# trains the GP (the paper's Tab. sim_comp_err) into results/; the full simulation study
# (collect, train, race both controllers, report, render) joins it as those parts land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
kart=build/release/experiments/kart
mkdir -p results
"$kart" track info --track tracks/indoor180.csv
"$kart" track raceline --track tracks/indoor180.csv --out results/indoor180_raceline.csv
for manoeuvre in straight_acceleration step_steer ramp_steer; do
  "$kart" sim --commands "experiments/manoeuvres/$manoeuvre.csv" --out "results/sim_$manoeuvre"
done
"$kart" race --track tracks/indoor180.csv --controller nominal --laps 3 --out results/race_nominal_indoor180
# The GP: data from ten randomised laps, validation from three more with another seed.
"$kart" collect --track tracks/indoor180.csv --laps 10 --seed 1 --out results/data_train
"$kart" collect --track tracks/indoor180.csv --laps 3 --seed 2 --out results/data_validation
"$kart" train --data results/data_train/dataset.csv --validation results/data_validation/dataset.csv \
  --out results/gp/model.json
echo "results are in $(pwd)/results"
