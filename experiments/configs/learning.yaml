# Learning that pays: the LbNMPC trained by the default pipeline (ten laps of the nominal
# NMPC, then learning rounds with the LbNMPC exploring, the cautious LbNMPC racing; all
# defaults) on data seeds, priors, plants and tracks, each raced three laps beside the
# nominal and the informed NMPC on the same plant (the table's lap_ratio_* columns).
# docs/gp.md shows its table.
#   kart campaign --config experiments/configs/learning.yaml --out results/campaigns/learning --jobs 2
name: learning
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
  collect_laps: 10
  race: {controller: gp}
cases:
  # Default mismatch, six data seeds, black box and grey box.
  - {name: default black box 1, collect_seed: 1, train.prior: zero}
  - {name: default black box 2, collect_seed: 2, train.prior: zero}
  - {name: default black box 3, collect_seed: 3, train.prior: zero}
  - {name: default black box 4, collect_seed: 4, train.prior: zero}
  - {name: default black box 5, collect_seed: 5, train.prior: zero}
  - {name: default black box 6, collect_seed: 6, train.prior: zero}
  - {name: default grey box 1, collect_seed: 1, train.prior: nominal}
  - {name: default grey box 2, collect_seed: 2, train.prior: nominal}
  - {name: default grey box 3, collect_seed: 3, train.prior: nominal}
  - {name: default grey box 4, collect_seed: 4, train.prior: nominal}
  - {name: default grey box 5, collect_seed: 5, train.prior: nominal}
  - {name: default grey box 6, collect_seed: 6, train.prior: nominal}
  # The large mismatch (configs/mismatch_large.yaml), three seeds.
  - name: large black box 1
    collect_seed: 1
    train.prior: zero
    mismatch: &large {yaw_inertia_scale: 1.05, tyre_front_peak_scale: 0.85,
                      tyre_rear_peak_scale: 0.85, tyre_stiffness_scale: 0.95,
                      tyre_curvature_e: 0.1, cog_forward_shift_m: -0.05}
  - {name: large black box 2, collect_seed: 2, train.prior: zero, mismatch: *large}
  - {name: large black box 3, collect_seed: 3, train.prior: zero, mismatch: *large}
  - {name: large grey box 1, collect_seed: 1, train.prior: nominal, mismatch: *large}
  - {name: large grey box 2, collect_seed: 2, train.prior: nominal, mismatch: *large}
  - {name: large grey box 3, collect_seed: 3, train.prior: nominal, mismatch: *large}
  # Other tracks, untuned.
  - {name: technical black box, track: tracks/technical.csv, train.prior: zero}
  - {name: technical grey box, track: tracks/technical.csv, train.prior: nominal}
  - {name: flowing black box, track: tracks/flowing.csv, train.prior: zero}
  - {name: flowing grey box, track: tracks/flowing.csv, train.prior: nominal}
