# How many nearest neighbours the LbNMPC's local GPs need (the paper: T_NN 30 for dvy/dt and
# 50 for d yaw_rate/dt): T_NN from 10 to 100 for both outputs, three laps each with the
# shipped GP model, against lap time and solve time.
#   kart campaign --config experiments/configs/t_nn_sweep.yaml --out results/campaigns/t_nn --jobs 2
name: t_nn_sweep
timeout_s: 1800
base:
  track: tracks/indoor180.csv
  laps: 3
  race:
    controller: gp
    gp_model: models/gp/indoor180.json
cases:
  - {name: T_NN 10, race.gp.t_nn_dvy: 10, race.gp.t_nn_dyaw_rate: 10}
  - {name: T_NN 20, race.gp.t_nn_dvy: 20, race.gp.t_nn_dyaw_rate: 20}
  - {name: T_NN 30, race.gp.t_nn_dvy: 30, race.gp.t_nn_dyaw_rate: 30}
  - {name: T_NN 50, race.gp.t_nn_dvy: 50, race.gp.t_nn_dyaw_rate: 50}
  - {name: T_NN 75, race.gp.t_nn_dvy: 75, race.gp.t_nn_dyaw_rate: 75}
  - {name: T_NN 100, race.gp.t_nn_dvy: 100, race.gp.t_nn_dyaw_rate: 100}
  - {name: paper (30 / 50), race.gp.t_nn_dvy: 30, race.gp.t_nn_dyaw_rate: 50}
