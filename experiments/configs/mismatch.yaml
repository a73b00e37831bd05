# The mismatch study: the default plant (small mismatch) and the large one (15 % less grip,
# CoG 5 cm back; configs/mismatch_large.yaml), each raced by the nominal NMPC, by the
# informed NMPC (the nominal model given the plant's parameters: the yardstick) and by the
# LbNMPC learned on that plant (the default pipeline: ten laps, two learning rounds; its
# rounds in runs/ID/learning/), and the large one by the nominal NMPC with Ipopt too.
#   kart campaign --config experiments/configs/mismatch.yaml --out results/campaigns/mismatch --jobs 2
name: mismatch
timeout_s: 3600
base:
  track: tracks/indoor180.csv
  laps: 3
cases:
  - name: default, nominal
  - name: default, informed
    race.controller: informed
  - name: default, gp
    race.controller: gp
    collect_laps: 10
    validation_laps: 3
  - name: large, nominal
    mismatch: &large {yaw_inertia_scale: 1.05, tyre_front_peak_scale: 0.85,
                      tyre_rear_peak_scale: 0.85, tyre_stiffness_scale: 0.95,
                      tyre_curvature_e: 0.1, cog_forward_shift_m: -0.05}
  - name: large, nominal, ipopt
    mismatch: *large
    race.solver: ipopt
  - name: large, informed
    mismatch: *large
    race.controller: informed
  - name: large, gp
    mismatch: *large
    race.controller: gp
    collect_laps: 10
    validation_laps: 3
