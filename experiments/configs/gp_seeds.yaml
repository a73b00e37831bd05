# How reliably the paper's pipeline gives a GP that races: collect (ten laps), validate
# (three laps, seed 100), train and race three laps, for six data seeds, with the paper's
# black-box GP and the grey box (the nominal model plus a GP of its residual), all our
# additions off (one collection, no mirrored data, lengthscales up to 100 stds, no guards, no caution). The same with our
# defaults is experiments/configs/learning.yaml; docs/gp.md has both tables.
#   kart campaign --config experiments/configs/gp_seeds.yaml --out results/campaigns/gp_seeds --jobs 2
name: gp_seeds
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
  collect_laps: 10
  validation_laps: 3
  validation_seed: 100
  learning: {rounds: 0}
  train: {mirror: false, training: {max_lengthscale: 100}}
  race:
    controller: gp
    gp: {speed_within_data: false, nominal_backup: false, cautious: {weight: 0}}
cases:
  - {name: black box, train.prior: zero}
  - {name: grey box, train.prior: nominal}
sweep:
  collect_seed: [1, 2, 3, 4, 5, 6]
