#pragma once
// Settings of the simulated kart (the plant): what the published kart parameters do not say
// (suspension, wheel inertia, actuators, sensors, resistance), and how far the plant is set
// apart from the nominal model ("mismatch"). Defaults are engineering estimates for a
// rental-class electric kart; each comment says where a figure comes from.

#include <string>
#include <vector>

#include "common/range.h"
#include "models/kart_params.h"

namespace kart::sim {

/// Rigid-body figures of the chassis that KartParams does not hold.
struct ChassisBodyConfig {
  double roll_inertia_kgm2 = 12.0;   ///< about the body x axis through the CoG (estimate)
  double pitch_inertia_kgm2 = 22.0;  ///< about the body y axis through the CoG (estimate)
  double half_length_m = 0.85;       ///< collision box, centred on the CoG
  double half_width_m = 0.65;
  double half_height_m = 0.18;

  template <class Visitor>
  void visit(Visitor& v) {
    v("roll_inertia_kgm2", roll_inertia_kgm2, "about body x through the CoG [kg m^2] (estimate)",
      Range::above(0, 1e3));
    v("pitch_inertia_kgm2", pitch_inertia_kgm2, "about body y through the CoG [kg m^2] (estimate)",
      Range::above(0, 1e3));
    v("half_length_m", half_length_m, "collision box half length [m]", Range::above(0, 5));
    v("half_width_m", half_width_m, "collision box half width [m]", Range::above(0, 5));
    v("half_height_m", half_height_m, "collision box half height [m]", Range::above(0, 5));
  }
};

/// Spring-damper between chassis and wheel, acting along the body's -z axis from a
/// hard point at the CoG's height above each wheel. Rest lengths are set so that the kart
/// at rest has its CoG at KartParams' cog_height_m.
struct SuspensionConfig {
  double stiffness_front_n_per_m = 70000.0;  ///< tyre + chassis flex (karts have no springs)
  double stiffness_rear_n_per_m = 56000.0;
  double damping_front_ns_per_m = 2200.0;  ///< about 0.5 of critical
  double damping_rear_ns_per_m = 1800.0;
  double travel_m = 0.04;          ///< compression beyond the static one before the bump stop
  double bump_stop_factor = 10.0;  ///< bump-stop stiffness as a multiple of the spring's

  template <class Visitor>
  void visit(Visitor& v) {
    v("stiffness_front_n_per_m", stiffness_front_n_per_m, "front spring [N/m]",
      Range::above(0, 1e7));
    v("stiffness_rear_n_per_m", stiffness_rear_n_per_m, "each rear spring [N/m]",
      Range::above(0, 1e7));
    v("damping_front_ns_per_m", damping_front_ns_per_m, "front damper [N s/m]", Range{0, 1e6});
    v("damping_rear_ns_per_m", damping_rear_ns_per_m, "each rear damper [N s/m]", Range{0, 1e6});
    v("travel_m", travel_m, "compression past the static one before the bump stop [m]",
      Range::above(0, 1));
    v("bump_stop_factor", bump_stop_factor, "bump-stop stiffness / spring stiffness [-]",
      Range{0, 1e3});
  }
};

/// Tyre behaviour beyond the published lateral Magic Formula.
struct TyreConfig {
  /// Longitudinal Magic Formula (not published for this kart; typical passenger-tyre shape,
  /// Pacejka, Tyre and Vehicle Dynamics, 3rd ed., 2012). Its peak is the lateral one's.
  double longitudinal_b = 12.0;
  double longitudinal_c = 1.65;
  double longitudinal_e = 0.0;
  /// Combined-slip weighting (MF 5.2 G_xa, G_yk; sample values of Pacejka 2012, Tab. 4.2).
  double combined_rbx1 = 13.0;  ///< B of G_xa at zero slip ratio
  double combined_rbx2 = 9.7;   ///< how B of G_xa falls with slip ratio
  double combined_rby1 = 10.6;  ///< B of G_yk at zero slip angle
  double combined_rby2 = 7.8;   ///< how B of G_yk falls with slip angle
  /// Relaxation lengths: the tyre's force lags its slip over this distance rolled. They make
  /// slip well defined down to standstill, where the tyre acts as a damped spring.
  double relaxation_lateral_m = 0.25;
  double relaxation_longitudinal_m = 0.10;
  /// Extra damping of the contact patch below `low_speed_m_per_s`, fading to 0 there.
  double low_speed_damping_ns_per_m = 1500.0;
  double low_speed_m_per_s = 1.0;
  double rolling_resistance = 0.015;  ///< C_rr [-]
  double wheel_inertia_front_kgm2 = 0.05;
  double wheel_inertia_rear_kgm2 = 0.25;  ///< wheel with the motor's rotor

  template <class Visitor>
  void visit(Visitor& v) {
    v("longitudinal_b", longitudinal_b, "longitudinal MF stiffness factor [-] (Pacejka 2012)",
      Range::above(0, 100));
    v("longitudinal_c", longitudinal_c, "longitudinal MF shape factor [-]", Range::above(0, 10));
    v("longitudinal_e", longitudinal_e, "longitudinal MF curvature factor [-]", Range{-10, 1});
    v("combined_rbx1", combined_rbx1, "combined slip G_xa: B at zero slip ratio [-]",
      Range{0, 100});
    v("combined_rbx2", combined_rbx2, "combined slip G_xa: fall of B with slip ratio [-]",
      Range{0, 100});
    v("combined_rby1", combined_rby1, "combined slip G_yk: B at zero slip angle [-]",
      Range{0, 100});
    v("combined_rby2", combined_rby2, "combined slip G_yk: fall of B with slip angle [-]",
      Range{0, 100});
    v("relaxation_lateral_m", relaxation_lateral_m, "lateral relaxation length [m]",
      Range::above(0, 10));
    v("relaxation_longitudinal_m", relaxation_longitudinal_m, "longitudinal relaxation [m]",
      Range::above(0, 10));
    v("low_speed_damping_ns_per_m", low_speed_damping_ns_per_m, "contact damping near 0 [N s/m]",
      Range{0, 1e5});
    v("low_speed_m_per_s", low_speed_m_per_s, "speed where that damping has faded [m/s]",
      Range::above(0, 10));
    v("rolling_resistance", rolling_resistance, "C_rr [-]", Range{0, 1});
    v("wheel_inertia_front_kgm2", wheel_inertia_front_kgm2, "front wheel spin inertia [kg m^2]",
      Range::above(0, 10));
    v("wheel_inertia_rear_kgm2", wheel_inertia_rear_kgm2, "rear wheel + rotor [kg m^2]",
      Range::above(0, 10));
  }
};

/// Air drag F = 1/2 rho CdA v^2 at the CoG.
struct AeroConfig {
  double drag_area_m2 = 0.5;  ///< Cd A of kart and driver (estimate)
  double air_density_kg_per_m3 = 1.2;

  template <class Visitor>
  void visit(Visitor& v) {
    v("drag_area_m2", drag_area_m2, "Cd A [m^2] (estimate)", Range{0, 10});
    v("air_density_kg_per_m3", air_density_kg_per_m3, "[kg/m^3]", Range{0, 10});
  }
};

/// The kart's low-level controllers: the motor controller that tracks acc_cmd and the
/// steer-by-wire column that tracks beta.
struct ActuatorConfig {
  double motor_lag_s = 0.03;                 ///< first-order lag of the motor torque
  bool acceleration_tracking = true;         ///< feed-forward of inertia and resistance + PI
  double tracking_kp = 0.8;                  ///< PI on the acceleration error [-]
  double tracking_ki_per_s = 6.0;            ///< [1/s]
  double tracking_filter_s = 0.02;           ///< low-pass of the measured acceleration
  double regen_fade_m_per_s = 0.5;           ///< negative motor torque fades out below this speed
  double steering_lag_s = 0.05;              ///< first-order lag of the column angle
  double steering_rate_max_rad_per_s = 4.0;  ///< column slew-rate limit

  template <class Visitor>
  void visit(Visitor& v) {
    v("motor_lag_s", motor_lag_s, "first-order lag of the motor torque [s]", Range{0, 10});
    v("acceleration_tracking", acceleration_tracking,
      "motor controller compensates inertia and resistance and closes a PI loop on acc_cmd; "
      "false: torque = m acc_cmd r / 2 only");
    v("tracking_kp", tracking_kp, "PI proportional gain on the acceleration error [-]",
      Range{0, 100});
    v("tracking_ki_per_s", tracking_ki_per_s, "PI integral gain [1/s]", Range::above(0, 1e3));
    v("tracking_filter_s", tracking_filter_s, "low-pass of the measured acceleration [s]",
      Range{0, 10});
    v("regen_fade_m_per_s", regen_fade_m_per_s, "negative motor torque fades below [m/s]",
      Range::above(0, 50));
    v("steering_lag_s", steering_lag_s, "first-order lag of the column angle [s]", Range{0, 10});
    v("steering_rate_max_rad_per_s", steering_rate_max_rad_per_s, "column slew limit [rad/s]",
      Range::above(0, 100));
  }
};

/// One sensor stream: sampled every 1/rate_hz, delivered latency_s later, with Gaussian
/// noise (standard deviation per field, in the field's unit) and a constant bias.
struct SensorChannelConfig {
  double rate_hz = 100.0;
  double latency_s = 0.0;
  double noise_std = 0.0;        ///< position [m] / velocity [m/s] / acceleration [m/s^2]
  double angle_noise_std = 0.0;  ///< yaw [rad] (pose) or yaw rate [rad/s] (velocity)
  double bias = 0.0;             ///< added to every sample of the channel's main fields
  double angle_bias = 0.0;       ///< added to yaw / yaw rate

  template <class Visitor>
  void visit(Visitor& v) {
    v("rate_hz", rate_hz, "sample rate [Hz]; a divisor of the physics rate", Range::above(0, 1e4));
    v("latency_s", latency_s, "delay from sampling to delivery [s]", Range{0, 10});
    v("noise_std", noise_std, "noise std of position [m] / velocity [m/s] / accel [m/s^2]",
      Range{0, 100});
    v("angle_noise_std", angle_noise_std, "noise std of yaw [rad] / yaw rate [rad/s]",
      Range{0, 10});
    v("bias", bias, "constant bias of the main fields", Range{-100, 100});
    v("angle_bias", angle_bias, "constant bias of yaw / yaw rate", Range{-10, 10});
  }
};

/// The kart's sensors: pose (x, y, yaw), body velocities (vx, vy, yaw rate), IMU (ax, ay).
struct SensorConfig {
  SensorChannelConfig pose{50.0};
  SensorChannelConfig velocity{100.0};
  SensorChannelConfig imu{200.0};
  int seed = 1;  ///< seed of the noise generator; one seed, one log

  template <class Visitor>
  void visit(Visitor& v) {
    v("pose", pose, "x, y [m], yaw [rad] (lidar localisation)");
    v("velocity", velocity, "vx, vy [m/s], yaw rate [rad/s] (state estimator, gyro)");
    v("imu", imu, "ax, ay [m/s^2] at the CoG, chassis frame");
    v("seed", seed, "seed of the noise generator", Range{0, 2147483647});
  }
};

/// How the plant differs from the nominal model: scales on the parameters both share.
/// The default is small but real; all 1 and e 0 make the plant's tyres the nominal ones.
struct MismatchConfig {
  double mass_scale = 1.0;
  double yaw_inertia_scale = 1.05;
  double tyre_front_peak_scale = 0.97;  ///< on D of the front axle
  double tyre_rear_peak_scale = 1.03;   ///< on D of the rear axle
  double tyre_stiffness_scale = 0.95;   ///< on B of both axles
  double tyre_curvature_e = 0.1;        ///< the plant's E (the nominal model has none)
  /// The plant's CoG this far ahead of the nominal one [m] (l_f shorter, l_r longer; the
  /// body and its footprint stay where they are).
  double cog_forward_shift_m = 0.0;

  template <class Visitor>
  void visit(Visitor& v) {
    v("mass_scale", mass_scale, "plant mass / nominal mass [-]", Range{0.1, 10});
    v("yaw_inertia_scale", yaw_inertia_scale, "plant Iz / nominal Iz [-]", Range{0.1, 10});
    v("tyre_front_peak_scale", tyre_front_peak_scale, "plant D / nominal D, front [-]",
      Range{0.1, 10});
    v("tyre_rear_peak_scale", tyre_rear_peak_scale, "plant D / nominal D, rear [-]",
      Range{0.1, 10});
    v("tyre_stiffness_scale", tyre_stiffness_scale, "plant B / nominal B, both axles [-]",
      Range{0.1, 10});
    v("tyre_curvature_e", tyre_curvature_e, "the plant's curvature factor E, both axles [-]",
      Range{-10, 1});
    v("cog_forward_shift_m", cog_forward_shift_m, "plant CoG ahead of the nominal one [m]",
      Range{-0.39, 0.39});
  }
};

/// One phase of a plant that changes during a run: from `from_s` of simulated time on, the
/// plant is `mismatch` (keys absent keep MismatchConfig's defaults, not the phase before's),
/// blended linearly from the plant in force over `ramp_s` (0: at once).
struct MismatchPhase {
  double from_s = 0.0;  ///< [s] of simulated time, >= 0
  double ramp_s = 0.0;  ///< [s], >= 0; the next phase starts no earlier than from_s + ramp_s
  MismatchConfig mismatch;

  template <class Visitor>
  void visit(Visitor& v) {
    v("from_s", from_s, "simulated time this plant takes over [s]", Range{0, 1e5});
    v("ramp_s", ramp_s, "blended in from the plant before over this long [s] (0: at once)",
      Range{0, 1e5});
    v("mismatch", mismatch, "the plant from then on (keys absent: the defaults)");
  }
};

/// When a run ends on its own.
struct TerminationConfig {
  double max_tilt_rad = 1.0;        ///< tilt of the body's up axis that is a roll-over (57 deg)
  double off_track_margin_m = 0.5;  ///< CoG this far outside a track edge ends the run
  double max_speed_m_per_s = 50.0;  ///< faster than this the physics has diverged
  double max_height_m = 2.0;        ///< CoG higher than this: the physics has diverged

  template <class Visitor>
  void visit(Visitor& v) {
    v("max_tilt_rad", max_tilt_rad, "tilt of the chassis that counts as a roll-over [rad]",
      Range::above(0, 3.15));
    v("max_speed_m_per_s", max_speed_m_per_s, "speed that counts as a diverged physics [m/s]",
      Range::above(0, 200));
    v("max_height_m", max_height_m, "CoG height that counts as a diverged physics [m]",
      Range::above(0, 100));
    v("off_track_margin_m", off_track_margin_m, "CoG this far past an edge ends the run [m]",
      Range{0, 100});
  }
};

/// Everything the simulator needs besides KartParams.
struct SimConfig {
  double physics_rate_hz = 1000.0;  ///< fixed physics step 1/rate
  double log_rate_hz = 100.0;       ///< rows of the sim log per second (0: no log)
  ChassisBodyConfig body;
  SuspensionConfig suspension;
  TyreConfig tyre;
  AeroConfig aero;
  ActuatorConfig actuators;
  SensorConfig sensors;
  MismatchConfig mismatch;  ///< the plant from the start
  /// Later plants, in order of from_s (empty: the plant never changes).
  std::vector<MismatchPhase> mismatch_schedule;
  TerminationConfig termination;

  template <class Visitor>
  void visit(Visitor& v) {
    v("physics_rate_hz", physics_rate_hz, "fixed physics rate [Hz]", Range{100, 1e4});
    v("log_rate_hz", log_rate_hz, "sim log rows per second [Hz]; a divisor of the physics rate",
      Range{0, 1e4});
    v("body", body, "");
    v("suspension", suspension, "");
    v("tyre", tyre, "");
    v("aero", aero, "");
    v("actuators", actuators, "");
    v("sensors", sensors, "");
    v("mismatch", mismatch, "the plant from the start");
    v("mismatch_schedule", mismatch_schedule,
      "later plants: [{from_s, ramp_s, mismatch}], in order of from_s");
    v("termination", termination, "");
  }
};

/// Loads a sim config file (fields absent keep their defaults) and validates it. Throws
/// InputError naming the file, line and field.
SimConfig loadSimConfig(const std::string& path);

/// Throws InputError (naming `source` and the field) if `config` cannot be simulated:
/// non-positive rates, inertias or stiffnesses, rates that do not divide the physics rate.
void validateSimConfig(const SimConfig& config, const std::string& source);

/// The phase in force at simulated time `t` [s]: 0 for config.mismatch, i for
/// config.mismatch_schedule[i - 1] (from its from_s on, its ramp included).
int mismatchPhaseAt(const SimConfig& config, double t);

/// The plant's mismatch at simulated time `t` [s]: the phase in force, blended linearly
/// from the one before while within its ramp.
MismatchConfig mismatchAt(const SimConfig& config, double t);

/// The plant's own kart: the nominal parameters with the mismatch scales applied.
KartParams plantParams(const KartParams& nominal, const MismatchConfig& mismatch);

}  // namespace kart::sim
