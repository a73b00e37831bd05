# A race config whose plant changes after the first lap of indoor180 (about 30.6 s with the
# launch): from 31 s on it is the large mismatch (configs/mismatch_large.yaml), the grip of
# both axles 15 % below the nominal model's. The learning-while-driving study races the
# adaptive LbNMPC, the fixed one, the nominal and the informed NMPC with it (docs/gp.md):
#   kart race --track tracks/indoor180.csv --config experiments/configs/plant_switch.yaml \
#     --controller gp --gp MODEL.json --adapt --laps 6 --out DIR
# Every controller races it with the rear-grip penalty (docs/controller.md): braking and
# cornering share the rear axle's grip in the plan; and with five times the paper's weight on
# the steering rate, which keeps the plan from flipping its steering from one step to the
# next into the first hairpin, where the switched plant's braked rear slides (docs/gp.md).
# The adaptive LbNMPC plans with the penalty by default (gp.online.rear_grip_weight), on
# the share of the rear grip it measures (gp.online.grip); here the fixed GP, the nominal
# and the informed NMPC beside it get the penalty too, on the kart's parameters.
sim:
  mismatch_schedule:
    - from_s: 31
      mismatch: {yaw_inertia_scale: 1.05, tyre_front_peak_scale: 0.85, tyre_rear_peak_scale: 0.85,
                 tyre_stiffness_scale: 0.95, tyre_curvature_e: 0.1, cog_forward_shift_m: -0.05}
ocp:
  weights: {rear_grip: 10, d_steer: 0.05}
