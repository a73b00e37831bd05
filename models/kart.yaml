# The kart of the paper: a RiMO SiNUS iON electric go-kart with torque vectoring and a
# steer-by-wire column. Published figures from ETH IDSC's public go-kart software
# (github idsc-frazzoli/retina); the file each comes from is named beside it.
# Read by the simulator and the nominal model (models/kart_params.h lists every key).
chassis:
  mass_kg: 186              # kart + driver + computer (gokart/calib/RimoSinusIonModel.java)
  yaw_inertia_kgm2: 20      # Iz (RimoSinusIonModel.java)
  cog_to_front_m: 0.73      # l_f (ChassisGeometry.java, modelDx.m)
  cog_to_rear_m: 0.46       # l_r (ChassisGeometry.java, modelDx.m); wheelbase 1.19 m
  half_track_front_m: 0.48  # (RimoAxleConstants.java)
  half_track_rear_m: 0.54   # w_r (RimoAxleConstants.java)
  cog_height_m: 0.25        # h
  footprint_front_m: 0.95   # CoG to the front of the kart (our estimate, not published)
  footprint_rear_m: 0.70    # CoG to the rear of the kart (our estimate)
  half_width_m: 0.65        # half width over the rear tyres (our estimate)
wheels:
  radius_front_m: 0.115
  radius_rear_m: 0.12
# Magic Formula, mass-normalised (D in m/s^2): the MPC set of core/mpc/MPCLudicConfig.java.
# E is not published; 0 gives their simplified formula.
tyre_front: {b: 9.0, c: 1.0, d: 7.8, e: 0.0}
tyre_rear: {b: 5.2, c: 1.1, d: 7.3, e: 0.0}
steering:
  map_linear: 0.94          # delta = 0.94 beta - 0.63 beta^3 (MPC config)
  map_cubic: -0.63
  column_max_rad: 0.5       # |beta| <= 0.5 (MPC config); tighter than the paper's pi/2
  wheel_max_rad: 0.4363     # 25 deg wheel angle cap (Java model)
drive:
  max_acceleration_coefficients: [1.917, -0.0114, -0.0151, 0.00239]  # a_max(v) (casadiGetMaxAcc.m)
  motor_power_w: 2800       # per rear motor (doc/gokart_hardware.md)
  motor_torque_nm: 95       # per rear wheel (doc/gokart_hardware.md)
  max_braking_mps2: 4.2     # the paper's bound on acc_cmd
  max_acceleration_cmd_mps2: 2.0  # the paper's bound on acc_cmd
  max_torque_vectoring_mps2: 1.7  # |tv| (torqueveccap.m)
  brake_front_share: 0.35   # front share of the friction-brake force (our estimate)
