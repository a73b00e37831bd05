# The paper's simulation study (Sec. sim) as a campaign: on indoor180, the nominal NMPC and
# the LbNMPC, whose GP is trained (SoD, local NN GPs of T_NN 30 / 50) on ten randomised,
# perturbed laps and validated on three more with another seed; three laps each. The
# paper's LbNMPC exactly (one collection, no mirrored data, lengthscales up to 100 stds, no guards, no caution) and ours
# (the defaults: learning rounds, mirrored data, the cautious LbNMPC; docs/gp.md) beside it.
#   kart campaign --config experiments/configs/paper_study.yaml --out results/campaigns/paper --jobs 2
name: paper_study
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
cases:
  - name: nominal
  - name: gp (the paper's)
    race.controller: gp
    collect_laps: 10
    validation_laps: 3
    learning.rounds: 0
    train: {mirror: false, training: {max_lengthscale: 100}}
    race.gp: {speed_within_data: false, nominal_backup: false, cautious: {weight: 0}}
  - name: gp (ours)
    race.controller: gp
    collect_laps: 10
    validation_laps: 3
