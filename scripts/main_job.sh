#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the main job (the README's first
# command). Today the main job describes the default track, computes its minimum-curvature
# reference line and runs the simulator's open-loop manoeuvres (straight-line acceleration,
# step steer, ramp steer) and races three laps with the nominal NMPC into results/; the
# full simulation study of the paper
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
echo "results are in $(pwd)/results"
