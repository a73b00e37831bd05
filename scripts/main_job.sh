#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the main job (the README's first
# command): the paper's simulation study on the default track, indoor180, into results/,
# and the learning that goes past it.
#  1. the track's statistics and its minimum-curvature reference line;
#  2. the simulator's open-loop manoeuvres (straight-line acceleration, step and ramp steer);
#  3. three laps with the nominal NMPC, and with the informed one (the nominal model given
#     the plant's own parameters: the yardstick of every learned controller);
#  4. GP data: ten randomised laps, and three more with another seed for validation;
#  5. the GP trained (SoD, NN) with its accelerations RMSE beside the paper's (Tab. sim_comp_err);
#  6. three laps with the LbNMPC: the paper's (its GP as the paper trains it, no guards, no
#     caution), ours on the same data (mirrored data, the cautious LbNMPC), the grey box
#     (nominal model + GP of its residual), and the shipped GP model (models/gp/indoor180.json,
#     a fixed regression reference);
#  7. the races side by side with the paper's lap times, one-step RMSE, solve times;
#  8. iterative learning (kart learn): black box and grey box, on the default plant and on
#     the large mismatch, each round's table and figure beside the nominal and informed NMPC;
#  9. the paper's figures of the races and of the GP's fit, and lap videos;
# 10. the nominal and the shipped GP controller raced again with Ipopt instead of the
#     real-time iteration;
# 11. campaigns on two workers: the mismatch study (experiments/configs/mismatch.yaml) and
#     the LbNMPC's T_NN from 10 to 100 (t_nn_sweep.yaml, the shipped model);
# 12. learning while driving: the grey box of step 8 (default plant) racing six laps on a
#     plant that loses grip after the first (experiments/configs/plant_switch.yaml), adaptive
#     (gp.online) beside fixed, nominal and informed, and adaptive against fixed on another
#     track (tracks/technical.csv), with the lap-by-lap figure.
# Every race runs in real time (--latency measured: the plant is charged the controller's
# compute time); learning and campaigns race with zero latency (deterministic).
# About 20-25 minutes after the build on a 2-core machine (the build: about 6-8 from scratch).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh release
kart=build/release/experiments/kart
track=tracks/indoor180.csv
# Races run in real time: the plant is charged the controller's measured compute time
# (docs/formats.md, "The controller's compute time").
realtime=(--latency measured)
mkdir -p results
begin=$(date +%s)
step=0
steps=12
say() {
  step=$((step + 1))
  local t=$(($(date +%s) - begin))
  printf '\n== main job %d/%d (%d:%02d): %s\n' "$step" "$steps" $((t / 60)) $((t % 60)) "$*"
}

say "the track and its reference line"
"$kart" track info --track "$track"
"$kart" track raceline --track "$track" --out results/indoor180_raceline.csv

say "open-loop manoeuvres in the simulator"
for manoeuvre in straight_acceleration step_steer ramp_steer; do
  "$kart" sim --commands "experiments/manoeuvres/$manoeuvre.csv" --out "results/sim_$manoeuvre"
done

say "three laps with the nominal NMPC, and with the informed NMPC (the plant's parameters)"
"$kart" race "${realtime[@]}" --track "$track" --controller nominal --laps 3 --out results/race_nominal_indoor180
"$kart" race "${realtime[@]}" --track "$track" --controller informed --laps 3 --out results/race_informed_indoor180

say "GP data: ten randomised laps (seed 1), three for validation (seed 2)"
"$kart" collect --track "$track" --laps 10 --seed 1 --out results/data_train
"$kart" collect --track "$track" --laps 3 --seed 2 --out results/data_validation

say "training the GP (Tab. sim_comp_err): the paper's, ours, the grey box"
printf 'mirror: false\ntraining: {max_lengthscale: 100}\n' >results/train_paper.yaml
"$kart" train --data results/data_train/dataset.csv --validation results/data_validation/dataset.csv \
  --config results/train_paper.yaml --out results/gp_paper/model.json
"$kart" train --data results/data_train/dataset.csv --validation results/data_validation/dataset.csv \
  --out results/gp/model.json
printf 'prior: nominal\n' >results/train_grey_box.yaml
"$kart" train --data results/data_train/dataset.csv --validation results/data_validation/dataset.csv \
  --config results/train_grey_box.yaml --out results/gp_grey_box/model.json

say "three laps with the LbNMPC: the paper's, ours, the grey box, the shipped GP model"
printf 'gp: {speed_within_data: false, nominal_backup: false, cautious: {weight: 0}}\n' \
  >results/race_paper.yaml
"$kart" race "${realtime[@]}" --track "$track" --controller gp --gp results/gp_paper/model.json --laps 3 \
  --config results/race_paper.yaml --out results/race_gp_paper_indoor180
"$kart" race "${realtime[@]}" --track "$track" --controller gp --gp results/gp/model.json --laps 3 \
  --out results/race_gp_indoor180
"$kart" race "${realtime[@]}" --track "$track" --controller gp --gp results/gp_grey_box/model.json --laps 3 \
  --out results/race_gp_grey_box_indoor180
"$kart" race "${realtime[@]}" --track "$track" --controller gp --gp models/gp/indoor180.json --laps 3 \
  --out results/race_gp_shipped_indoor180

say "the races beside the paper's (Sec. sim, Tab. RMSE_simulation)"
"$kart" compare --runs results/race_nominal_indoor180 results/race_informed_indoor180 \
  results/race_gp_paper_indoor180 results/race_gp_indoor180 results/race_gp_grey_box_indoor180 \
  results/race_gp_shipped_indoor180 --out results/compare_indoor180.md

say "iterative learning: black box and grey box, default plant and large mismatch"
# Two at a time, one per core; each resumes if its directory is of the same settings.
printf 'train: {prior: nominal}\n' >results/learn_grey_box.yaml
learn() {  # NAME PRIOR_CONFIG [--mismatch FILE]
  local name=$1 config=$2
  shift 2
  "$kart" learn --track "$track" --out "results/learn/$name" --seed 1 --config "$config" "$@" \
    >"results/learn/$name.log" 2>&1 || { echo "main job: kart learn $name failed:"; tail -3 "results/learn/$name.log"; }
  tail -4 "results/learn/$name.log"
}
rm -rf results/learn  # afresh: a directory of the same settings would be resumed
mkdir -p results/learn
printf '{}\n' >results/learn_black_box.yaml
learn black_box_default results/learn_black_box.yaml &
learn grey_box_default results/learn_grey_box.yaml
wait
learn black_box_large results/learn_black_box.yaml --mismatch configs/mismatch_large.yaml &
learn grey_box_large results/learn_grey_box.yaml --mismatch configs/mismatch_large.yaml
wait
for plant in default large; do
  runs=("results/learn/black_box_$plant/references/nominal" "results/learn/black_box_$plant/references/informed")
  for box in black_box grey_box; do
    last=$(ls -d "results/learn/${box}_$plant"/round_* 2>/dev/null | sort -V | tail -1)
    [ -n "$last" ] && runs+=("$last/race")
  done
  "$kart" compare --runs "${runs[@]}" --out "results/compare_learning_$plant.md"
done

say "the paper's figures, and lap videos (chase camera, 1280x720, 30 fps)"
"$kart" report --runs results/race_nominal_indoor180 results/race_informed_indoor180 \
  results/race_gp_paper_indoor180 results/race_gp_indoor180 \
  results/race_gp_grey_box_indoor180 results/race_gp_shipped_indoor180 \
  --labels nominal informed "GP (the paper's)" "GP (ours, black box)" "GP (ours, grey box)" \
  "GP (shipped model)" \
  --model results/gp/model.json --data results/data_validation/dataset.csv \
  --out results/report_indoor180
for run in race_gp_indoor180 race_gp_shipped_indoor180 race_nominal_indoor180; do
  "$kart" render --run "results/$run" --out "results/videos/$run.mp4"
done

say "the solvers: the nominal and the shipped GP controller again with Ipopt on the whole NLP"
# (The shipped model: a GP that races makes a comparison of solvers, one that crashes not.)
# The two races at once, one per core (each is single-threaded; their solve times are then
# taken side by side, not alone: tests/bench/nmpc_bench is the reference for speed).
"$kart" race "${realtime[@]}" --track "$track" --controller nominal --solver ipopt --laps 3 \
  --out results/race_nominal_ipopt_indoor180 &
nominal_ipopt=$!
"$kart" race "${realtime[@]}" --track "$track" --controller gp --gp models/gp/indoor180.json --solver ipopt \
  --laps 3 --out results/race_gp_shipped_ipopt_indoor180
wait "$nominal_ipopt"
"$kart" compare --runs results/race_nominal_indoor180 results/race_nominal_ipopt_indoor180 \
  results/race_gp_shipped_indoor180 results/race_gp_shipped_ipopt_indoor180 \
  --out results/compare_solvers_indoor180.md

say "campaigns on two workers: the mismatch study, and T_NN from 10 to 100"
# A failed run is in its table; the main job goes on. Each starts afresh: a campaign
# resumes the runs its directory holds, and this run of the main job may be of other code.
for campaign in mismatch t_nn_sweep; do
  rm -rf "results/campaigns/$campaign"
  "$kart" campaign --config "experiments/configs/$campaign.yaml" --out "results/campaigns/$campaign" \
    --jobs 2 || echo "main job: a run of $campaign failed; see results/campaigns/$campaign/table.md"
done

say "learning while driving: a plant that loses grip after lap 1, and another track"
model=results/learn/grey_box_default/model.json
if [ -f "$model" ]; then
  switch=experiments/configs/plant_switch.yaml
  rm -rf results/adapt
  "$kart" race "${realtime[@]}" --track "$track" --config "$switch" --controller gp --gp "$model" --adapt --laps 6 \
    --out results/adapt/switch_adaptive &
  "$kart" race "${realtime[@]}" --track "$track" --config "$switch" --controller gp --gp "$model" --laps 6 \
    --out results/adapt/switch_fixed
  wait
  "$kart" race "${realtime[@]}" --track "$track" --config "$switch" --controller nominal --laps 6 \
    --out results/adapt/switch_nominal &
  "$kart" race "${realtime[@]}" --track "$track" --config "$switch" --controller informed --laps 6 \
    --out results/adapt/switch_informed
  wait
  "$kart" race "${realtime[@]}" --track tracks/technical.csv --controller gp --gp "$model" --adapt --laps 6 \
    --out results/adapt/technical_adaptive &
  "$kart" race "${realtime[@]}" --track tracks/technical.csv --controller gp --gp "$model" --laps 6 \
    --out results/adapt/technical_fixed
  wait
  "$kart" report --runs results/adapt/switch_adaptive results/adapt/switch_fixed \
    results/adapt/switch_nominal results/adapt/switch_informed \
    --labels "adaptive GP" "fixed GP" nominal informed --out results/adapt/report_switch
  "$kart" report --runs results/adapt/technical_adaptive results/adapt/technical_fixed \
    --labels "adaptive GP" "fixed GP" --out results/adapt/report_technical
else
  echo "main job: no grey box from the learning step ($model); learning while driving skipped"
fi

t=$(($(date +%s) - begin))
cat >results/README.md <<INDEX
# Results of the main job

Written by \`bash scripts/main_job.sh\` in $((t / 60)) min $((t % 60)) s after the build.

| what | where |
|---|---|
| the GP's accelerations RMSE beside the paper's (Tab. sim_comp_err): the paper's training, ours, the grey box | gp_paper/train_report.md, gp/train_report.md, gp_grey_box/train_report.md |
| lap times, one-step RMSE, solve times beside the paper's (Sec. sim, Tab. RMSE_simulation): nominal, informed, the paper's LbNMPC, ours, the grey box, the shipped model | compare_indoor180.md |
| iterative learning, per round: data, SoD, lap time against the nominal and informed NMPC, violation, one-step RMSE, solve times, coverage | learn/*/rounds.md, learn/*/rounds.png |
| the learned controllers' last rounds beside the nominal and informed NMPC, default plant and large mismatch | compare_learning_default.md, compare_learning_large.md |
| the same races with Ipopt against the real-time iteration | compare_solvers_indoor180.md |
| learning while driving: lap times and one-step RMSE lap by lap, adaptive / fixed GP / nominal / informed on a plant that loses grip after lap 1 (with what learning removed of the change's error), and on another track | adapt/report_switch/laps.md, adapt/report_switch/laps.png, adapt/report_technical/laps.md |
| the paper's figures (lines, speed, sideslip, commands, gg, a corner, the GP's fit) and tables | report_indoor180/ |
| lap videos: the LbNMPC (ours, trained now, and the shipped model), the nominal NMPC | videos/race_gp_indoor180.mp4, videos/race_gp_shipped_indoor180.mp4, videos/race_nominal_indoor180.mp4 |
| the races (logs, plans, summaries) | race_*_indoor180/ |
| the GP data and models | data_train/, data_validation/, gp_paper/, gp/, gp_grey_box/ |
| the mismatch study (default and large mismatch: nominal, informed, the learned LbNMPC; Ipopt) | campaigns/mismatch/table.md, figures/ |
| the LbNMPC's T_NN from 10 to 100: lap and solve times against it | campaigns/t_nn_sweep/table.md, figures/ |
| open-loop manoeuvres | sim_*/ |
| the minimum-curvature reference line | indoor180_raceline.csv |
INDEX
echo
echo "main job: done in $((t / 60)) min $((t % 60)) s after the build; results in $(pwd)/results:"
sed -n '/^| what/,$p' results/README.md
