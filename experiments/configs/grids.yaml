# Shooting grids (the paper's Sec. grid): 80 uniform intervals of one base step (0.3 m),
# the paper's non-uniform grid G (33 nodes, fine near the kart), and 33 uniform intervals
# over the same 24 m horizon; for the nominal NMPC and the LbNMPC (the shipped GP model).
#   kart campaign --config experiments/configs/grids.yaml --out results/campaigns/grids --jobs 2
name: grids
timeout_s: 1800
base:
  track: tracks/indoor180.csv
  laps: 3
  race:
    gp_model: models/gp/indoor180.json
cases:
  - {name: uniform 80, race.ocp.uniform_intervals: 80}
  - {name: paper G, race.ocp.uniform_intervals: 0}
  - {name: uniform 33, race.ocp.uniform_intervals: 33}
sweep:
  race.controller: [nominal, gp]
