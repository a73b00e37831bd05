# A large mismatch (the mismatch study of docs/gp.md): the default's inertia, stiffness and E, with 15 %
# less grip on both axles than the nominal model believes in and the centre of mass 5 cm
# further back (l_f 0.78 m, l_r 0.41 m instead of 0.73 / 0.46), as with a heavier driver:
# the kart understeers more than the model says. (10 cm forward, tried first, spins the
# kart on corner exit even under a data-collection driver believing in 30 % less grip.) Use with `kart race|collect --mismatch configs/mismatch_large.yaml`.
mass_scale: 1.0
yaw_inertia_scale: 1.05
tyre_front_peak_scale: 0.85
tyre_rear_peak_scale: 0.85
tyre_stiffness_scale: 0.95
tyre_curvature_e: 0.1
cog_forward_shift_m: -0.05
