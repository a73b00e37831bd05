# How the simulated kart (the plant) differs from the nominal model: the simulator's
# default, small but real (docs/simulator.md). Use with `kart race|collect --mismatch`.
mass_scale: 1.0
yaw_inertia_scale: 1.05
tyre_front_peak_scale: 0.97
tyre_rear_peak_scale: 1.03
tyre_stiffness_scale: 0.95
tyre_curvature_e: 0.1
cog_forward_shift_m: 0.0
