# How reliably the pipeline gives a GP that races: collect (ten laps), validate (three laps,
# seed 100), train and race three laps, for six data seeds, with the paper's black-box GP
# and the grey box (the nominal model plus a GP of its residual). docs/gp.md has the table.
#   kart campaign --config experiments/configs/gp_seeds.yaml --out results/campaigns/gp_seeds --jobs 2
name: gp_seeds
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
  collect_laps: 10
  validation_laps: 3
  validation_seed: 100
  race: {controller: gp}
cases:
  - {name: black box, train.prior: zero}
  - {name: grey box, train.prior: nominal}
sweep:
  collect_seed: [1, 2, 3, 4, 5, 6]
