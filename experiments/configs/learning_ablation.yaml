# What each part of the learning pipeline contributes on its own: the learning campaign's
# default-mismatch cases (indoor180, six data seeds, black and grey box) with one part
# switched off per block. docs/gp.md shows its table beside learning.yaml's.
#   kart campaign --config experiments/configs/learning_ablation.yaml --out results/campaigns/learning_ablation --jobs 2
name: learning_ablation
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
  collect_laps: 10
  race: {controller: gp}
cases:
  # 2 off: the paper's single collect-train-race (round 0 only).
  - {name: one round black box 1, collect_seed: 1, train.prior: zero, learning.rounds: 0}
  - {name: one round black box 2, collect_seed: 2, train.prior: zero, learning.rounds: 0}
  - {name: one round black box 3, collect_seed: 3, train.prior: zero, learning.rounds: 0}
  - {name: one round black box 4, collect_seed: 4, train.prior: zero, learning.rounds: 0}
  - {name: one round black box 5, collect_seed: 5, train.prior: zero, learning.rounds: 0}
  - {name: one round black box 6, collect_seed: 6, train.prior: zero, learning.rounds: 0}
  - {name: one round grey box 1, collect_seed: 1, train.prior: nominal, learning.rounds: 0}
  - {name: one round grey box 2, collect_seed: 2, train.prior: nominal, learning.rounds: 0}
  - {name: one round grey box 3, collect_seed: 3, train.prior: nominal, learning.rounds: 0}
  - {name: one round grey box 4, collect_seed: 4, train.prior: nominal, learning.rounds: 0}
  - {name: one round grey box 5, collect_seed: 5, train.prior: nominal, learning.rounds: 0}
  - {name: one round grey box 6, collect_seed: 6, train.prior: nominal, learning.rounds: 0}
  # 3 off: no uncertainty penalty racing or exploring.
  - {name: plain black box 1, collect_seed: 1, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain black box 2, collect_seed: 2, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain black box 3, collect_seed: 3, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain black box 4, collect_seed: 4, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain black box 5, collect_seed: 5, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain black box 6, collect_seed: 6, train.prior: zero, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 1, collect_seed: 1, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 2, collect_seed: 2, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 3, collect_seed: 3, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 4, collect_seed: 4, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 5, collect_seed: 5, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  - {name: plain grey box 6, collect_seed: 6, train.prior: nominal, race.gp.cautious.weight: 0, learning.explore.cautious.weight: 0}
  # 4 off: later rounds drive the racing LbNMPC as it is.
  - {name: no exploration black box 1, collect_seed: 1, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration black box 2, collect_seed: 2, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration black box 3, collect_seed: 3, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration black box 4, collect_seed: 4, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration black box 5, collect_seed: 5, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration black box 6, collect_seed: 6, train.prior: zero, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 1, collect_seed: 1, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 2, collect_seed: 2, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 3, collect_seed: 3, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 4, collect_seed: 4, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 5, collect_seed: 5, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  - {name: no exploration grey box 6, collect_seed: 6, train.prior: nominal, learning.explore: {perturbation: {acc_std: 0, steer_std: 0, tv_std: 0}, line_offset_max_m: 0, weight_decades: 0, speed_margin_m_per_s: 0}}
  # 4 off: no left-right mirrored samples.
  - {name: no mirror black box 1, collect_seed: 1, train.prior: zero, train.mirror: false}
  - {name: no mirror black box 2, collect_seed: 2, train.prior: zero, train.mirror: false}
  - {name: no mirror black box 3, collect_seed: 3, train.prior: zero, train.mirror: false}
  - {name: no mirror black box 4, collect_seed: 4, train.prior: zero, train.mirror: false}
  - {name: no mirror black box 5, collect_seed: 5, train.prior: zero, train.mirror: false}
  - {name: no mirror black box 6, collect_seed: 6, train.prior: zero, train.mirror: false}
  - {name: no mirror grey box 1, collect_seed: 1, train.prior: nominal, train.mirror: false}
  - {name: no mirror grey box 2, collect_seed: 2, train.prior: nominal, train.mirror: false}
  - {name: no mirror grey box 3, collect_seed: 3, train.prior: nominal, train.mirror: false}
  - {name: no mirror grey box 4, collect_seed: 4, train.prior: nominal, train.mirror: false}
  - {name: no mirror grey box 5, collect_seed: 5, train.prior: nominal, train.mirror: false}
  - {name: no mirror grey box 6, collect_seed: 6, train.prior: nominal, train.mirror: false}
