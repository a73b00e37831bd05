#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the main job (the README's first
# command): the paper's simulation study on the default track. It describes the track,
# computes its minimum-curvature reference line, runs the simulator's open-loop manoeuvres
# (straight-line acceleration, step steer, ramp steer), races three laps with the nominal
# NMPC, collects GP data and trains the GP (Tab. sim_comp_err), races three laps with the
# LbNMPC and compares the two (Sec. sim, Tab. RMSE_simulation), all with the default solver
# (the real-time iteration), races a grey-box GP (nominal model + GP residual) beside them,
# draws the paper's figures, renders lap videos, races nominal and GP again with Ipopt to
# compare the solvers, then repeats collect, train, race and compare under a large model
# mismatch (the nominal controller with either solver); all into results/ (about 20 min,
# half of it the build).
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
"$kart" race --track tracks/indoor180.csv --controller gp --gp results/gp/model.json --laps 3 \
  --out results/race_gp_indoor180
# Past the paper: the grey box, a GP of what the nominal model gets wrong, on the same data.
printf 'prior: nominal\n' >results/train_grey_box.yaml
"$kart" train --data results/data_train/dataset.csv --validation results/data_validation/dataset.csv \
  --config results/train_grey_box.yaml --out results/gp_grey_box/model.json
"$kart" race --track tracks/indoor180.csv --controller gp --gp results/gp_grey_box/model.json \
  --laps 3 --out results/race_gp_grey_box_indoor180
"$kart" compare --runs results/race_nominal_indoor180 results/race_gp_indoor180 \
  results/race_gp_grey_box_indoor180 --out results/compare_indoor180.md
# The paper's figures and tables of the three runs and of the GP's fit, and lap videos
# (chase camera, 1280x720, 30 fps) of both controllers.
"$kart" report --runs results/race_nominal_indoor180 results/race_gp_indoor180 \
  results/race_gp_grey_box_indoor180 --labels nominal "GP (black box)" "GP (grey box)" \
  --model results/gp/model.json --data results/data_validation/dataset.csv \
  --out results/report_indoor180
for run in race_nominal_indoor180 race_gp_indoor180; do
  "$kart" render --run "results/$run" --out "results/$run/laps.mp4"
done
# The solvers: the same two races with Ipopt solving the whole NLP every step.
"$kart" race --track tracks/indoor180.csv --controller nominal --solver ipopt --laps 3 \
  --out results/race_nominal_ipopt_indoor180
"$kart" race --track tracks/indoor180.csv --controller gp --gp results/gp/model.json --solver ipopt \
  --laps 3 --out results/race_gp_ipopt_indoor180
"$kart" compare --runs results/race_nominal_indoor180 results/race_nominal_ipopt_indoor180 \
  results/race_gp_indoor180 results/race_gp_ipopt_indoor180 --out results/compare_solvers_indoor180.md

# The mismatch study: a plant with 15 % less grip and its CoG 5 cm back. The collecting
# driver believes in less grip so that it survives (configs/collect_large_mismatch.yaml).
large=(--mismatch configs/mismatch_large.yaml)
collect_large=(--config configs/collect_large_mismatch.yaml "${large[@]}")
"$kart" collect --track tracks/indoor180.csv --laps 10 --seed 1 "${collect_large[@]}" \
  --out results/mismatch_large/data_train
"$kart" collect --track tracks/indoor180.csv --laps 3 --seed 2 "${collect_large[@]}" \
  --out results/mismatch_large/data_validation
"$kart" train --data results/mismatch_large/data_train/dataset.csv \
  --validation results/mismatch_large/data_validation/dataset.csv --out results/mismatch_large/gp/model.json
"$kart" race --track tracks/indoor180.csv --laps 3 "${large[@]}" --out results/mismatch_large/race_nominal
"$kart" race --track tracks/indoor180.csv --laps 3 "${large[@]}" --solver ipopt \
  --out results/mismatch_large/race_nominal_ipopt
"$kart" race --track tracks/indoor180.csv --laps 3 "${large[@]}" --controller gp \
  --gp results/mismatch_large/gp/model.json --out results/mismatch_large/race_gp
"$kart" compare --runs results/mismatch_large/race_nominal results/mismatch_large/race_nominal_ipopt \
  results/mismatch_large/race_gp \
  --out results/mismatch_large/compare.md
echo "results are in $(pwd)/results"
