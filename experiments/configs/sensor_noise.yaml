# Sensor noise: none, the default data-collection level (pose 2 cm / 0.005 rad, velocity
# 0.02 m/s / 0.005 rad/s, IMU 0.1 m/s^2) and twice that, in the training data and in the
# race alike; each case collects, trains and races the LbNMPC.
#   kart campaign --config experiments/configs/sensor_noise.yaml --out results/campaigns/noise --jobs 2
name: sensor_noise
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
  collect_laps: 10
  validation_laps: 3
  race: {controller: gp}
cases:
  - name: none
    collect.race.sim.sensors: {pose: {noise_std: 0, angle_noise_std: 0},
                               velocity: {noise_std: 0, angle_noise_std: 0}, imu: {noise_std: 0}}
  - name: default
    race.sim.sensors: {pose: {noise_std: 0.02, angle_noise_std: 0.005},
                       velocity: {noise_std: 0.02, angle_noise_std: 0.005}, imu: {noise_std: 0.1}}
  - name: double
    collect.race.sim.sensors: {pose: {noise_std: 0.04, angle_noise_std: 0.01},
                               velocity: {noise_std: 0.04, angle_noise_std: 0.01}, imu: {noise_std: 0.2}}
    race.sim.sensors: {pose: {noise_std: 0.04, angle_noise_std: 0.01},
                       velocity: {noise_std: 0.04, angle_noise_std: 0.01}, imu: {noise_std: 0.2}}
