#include "sim/sim_config.h"

#include <array>
#include <cmath>
#include <type_traits>

#include "common/config.h"
#include "common/input_error.h"

namespace kart::sim {
namespace {

/// A rate that must divide the physics rate (so that samples fall on physics steps).
void requireDivisor(double rate, double physics_rate, const std::string& source,
                    const std::string& field) {
  requirePositive(rate, source, field);
  const double ratio = physics_rate / rate;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw InputError(source, 0, field,
                     "must divide the physics rate " + std::to_string(physics_rate) + " Hz");
  }
}

void validateChannel(const SensorChannelConfig& c, double physics_rate, const std::string& source,
                     const std::string& name) {
  requireDivisor(c.rate_hz, physics_rate, source, "sensors." + name + ".rate_hz");
  requireNonNegative(c.latency_s, source, "sensors." + name + ".latency_s");
  requireNonNegative(c.noise_std, source, "sensors." + name + ".noise_std");
  requireNonNegative(c.angle_noise_std, source, "sensors." + name + ".angle_noise_std");
  if (!std::isfinite(c.bias)) {
    throw InputError(source, 0, "sensors." + name + ".bias", "not finite");
  }
  if (!std::isfinite(c.angle_bias)) {
    throw InputError(source, 0, "sensors." + name + ".angle_bias", "not finite");
  }
}

void validateMismatch(const MismatchConfig& m, const std::string& source, const std::string& key) {
  requirePositive(m.mass_scale, source, key + ".mass_scale");
  requirePositive(m.yaw_inertia_scale, source, key + ".yaw_inertia_scale");
  requirePositive(m.tyre_front_peak_scale, source, key + ".tyre_front_peak_scale");
  requirePositive(m.tyre_rear_peak_scale, source, key + ".tyre_rear_peak_scale");
  requirePositive(m.tyre_stiffness_scale, source, key + ".tyre_stiffness_scale");
  if (!(std::abs(m.cog_forward_shift_m) < 0.4)) {
    throw InputError(source, 0, key + ".cog_forward_shift_m",
                     "must be within +-0.4 m (the CoG stays between the axles)");
  }
  if (!(m.tyre_curvature_e <= 1.0)) {
    throw InputError(source, 0, key + ".tyre_curvature_e", "must be <= 1");
  }
}

/// Pointers to a visitable struct's double fields, in the order it visits them.
struct DoubleFields {
  std::array<double*, 16> fields{};
  std::size_t count = 0;
  template <class T>
  void operator()(const char* /*key*/, T& field, const char* /*doc*/) {
    if constexpr (std::is_same_v<T, double>) fields.at(count++) = &field;
  }
};

}  // namespace

void validateSimConfig(const SimConfig& c, const std::string& source) {
  requirePositive(c.physics_rate_hz, source, "physics_rate_hz");
  if (c.log_rate_hz != 0.0) requireDivisor(c.log_rate_hz, c.physics_rate_hz, source, "log_rate_hz");
  requirePositive(c.body.roll_inertia_kgm2, source, "body.roll_inertia_kgm2");
  requirePositive(c.body.pitch_inertia_kgm2, source, "body.pitch_inertia_kgm2");
  requirePositive(c.body.half_length_m, source, "body.half_length_m");
  requirePositive(c.body.half_width_m, source, "body.half_width_m");
  requirePositive(c.body.half_height_m, source, "body.half_height_m");
  requirePositive(c.suspension.stiffness_front_n_per_m, source,
                  "suspension.stiffness_front_n_per_m");
  requirePositive(c.suspension.stiffness_rear_n_per_m, source, "suspension.stiffness_rear_n_per_m");
  requireNonNegative(c.suspension.damping_front_ns_per_m, source,
                     "suspension.damping_front_ns_per_m");
  requireNonNegative(c.suspension.damping_rear_ns_per_m, source,
                     "suspension.damping_rear_ns_per_m");
  requirePositive(c.suspension.travel_m, source, "suspension.travel_m");
  requireNonNegative(c.suspension.bump_stop_factor, source, "suspension.bump_stop_factor");
  requirePositive(c.tyre.longitudinal_b, source, "tyre.longitudinal_b");
  requirePositive(c.tyre.longitudinal_c, source, "tyre.longitudinal_c");
  if (!(c.tyre.longitudinal_e <= 1.0)) {
    throw InputError(source, 0, "tyre.longitudinal_e", "must be <= 1");
  }
  requireNonNegative(c.tyre.combined_rbx1, source, "tyre.combined_rbx1");
  requireNonNegative(c.tyre.combined_rbx2, source, "tyre.combined_rbx2");
  requireNonNegative(c.tyre.combined_rby1, source, "tyre.combined_rby1");
  requireNonNegative(c.tyre.combined_rby2, source, "tyre.combined_rby2");
  requirePositive(c.tyre.relaxation_lateral_m, source, "tyre.relaxation_lateral_m");
  requirePositive(c.tyre.relaxation_longitudinal_m, source, "tyre.relaxation_longitudinal_m");
  requireNonNegative(c.tyre.low_speed_damping_ns_per_m, source, "tyre.low_speed_damping_ns_per_m");
  requirePositive(c.tyre.low_speed_m_per_s, source, "tyre.low_speed_m_per_s");
  requireNonNegative(c.tyre.rolling_resistance, source, "tyre.rolling_resistance");
  requirePositive(c.tyre.wheel_inertia_front_kgm2, source, "tyre.wheel_inertia_front_kgm2");
  requirePositive(c.tyre.wheel_inertia_rear_kgm2, source, "tyre.wheel_inertia_rear_kgm2");
  requireNonNegative(c.aero.drag_area_m2, source, "aero.drag_area_m2");
  requireNonNegative(c.aero.air_density_kg_per_m3, source, "aero.air_density_kg_per_m3");
  requireNonNegative(c.actuators.motor_lag_s, source, "actuators.motor_lag_s");
  requireNonNegative(c.actuators.tracking_kp, source, "actuators.tracking_kp");
  requirePositive(c.actuators.tracking_ki_per_s, source, "actuators.tracking_ki_per_s");
  requireNonNegative(c.actuators.tracking_filter_s, source, "actuators.tracking_filter_s");
  requirePositive(c.actuators.regen_fade_m_per_s, source, "actuators.regen_fade_m_per_s");
  requireNonNegative(c.actuators.steering_lag_s, source, "actuators.steering_lag_s");
  requirePositive(c.actuators.steering_rate_max_rad_per_s, source,
                  "actuators.steering_rate_max_rad_per_s");
  validateChannel(c.sensors.pose, c.physics_rate_hz, source, "pose");
  validateChannel(c.sensors.velocity, c.physics_rate_hz, source, "velocity");
  validateChannel(c.sensors.imu, c.physics_rate_hz, source, "imu");
  validateMismatch(c.mismatch, source, "mismatch");
  double earliest = 0.0;  // the next phase's from_s at least
  for (std::size_t i = 0; i < c.mismatch_schedule.size(); ++i) {
    const MismatchPhase& phase = c.mismatch_schedule[i];
    const std::string key = "mismatch_schedule[" + std::to_string(i) + "]";
    requireNonNegative(phase.from_s, source, key + ".from_s");
    requireNonNegative(phase.ramp_s, source, key + ".ramp_s");
    if (phase.from_s < earliest) {
      throw InputError(source, 0, key + ".from_s",
                       "overlaps the phase before (starts before its from_s + ramp_s = " +
                           std::to_string(earliest) + " s)");
    }
    earliest = phase.from_s + phase.ramp_s;
    validateMismatch(phase.mismatch, source, key + ".mismatch");
  }
  requirePositive(c.termination.max_tilt_rad, source, "termination.max_tilt_rad");
  requirePositive(c.termination.max_speed_m_per_s, source, "termination.max_speed_m_per_s");
  requirePositive(c.termination.max_height_m, source, "termination.max_height_m");
  requireNonNegative(c.termination.off_track_margin_m, source, "termination.off_track_margin_m");
}

SimConfig loadSimConfig(const std::string& path) {
  SimConfig config;
  loadConfigFile(path, config);
  validateSimConfig(config, path);
  return config;
}

int mismatchPhaseAt(const SimConfig& config, double t) {
  int phase = 0;
  for (std::size_t i = 0; i < config.mismatch_schedule.size(); ++i) {
    if (t >= config.mismatch_schedule[i].from_s) phase = static_cast<int>(i) + 1;
  }
  return phase;
}

MismatchConfig mismatchAt(const SimConfig& config, double t) {
  const int phase = mismatchPhaseAt(config, t);
  if (phase == 0) return config.mismatch;
  const MismatchPhase& now = config.mismatch_schedule[static_cast<std::size_t>(phase - 1)];
  if (!(now.ramp_s > 0.0) || t >= now.from_s + now.ramp_s) return now.mismatch;
  // Within the ramp, from the phase before at its end (its ramp is over: phases do not
  // overlap).
  const MismatchConfig& before =
      phase == 1 ? config.mismatch
                 : config.mismatch_schedule[static_cast<std::size_t>(phase - 2)].mismatch;
  const double w = (t - now.from_s) / now.ramp_s;
  MismatchConfig blended = before;
  MismatchConfig target = now.mismatch;
  DoubleFields from, to;
  blended.visit(from);
  target.visit(to);
  for (std::size_t i = 0; i < from.count; ++i) {
    *from.fields[i] += w * (*to.fields[i] - *from.fields[i]);
  }
  return blended;
}

KartParams plantParams(const KartParams& nominal, const MismatchConfig& m) {
  KartParams plant = nominal;
  plant.chassis.mass_kg *= m.mass_scale;
  plant.chassis.yaw_inertia_kgm2 *= m.yaw_inertia_scale;
  plant.tyre_front.d *= m.tyre_front_peak_scale;
  plant.tyre_rear.d *= m.tyre_rear_peak_scale;
  plant.tyre_front.b *= m.tyre_stiffness_scale;
  plant.tyre_rear.b *= m.tyre_stiffness_scale;
  plant.tyre_front.e = m.tyre_curvature_e;
  plant.tyre_rear.e = m.tyre_curvature_e;
  plant.chassis.cog_to_front_m -= m.cog_forward_shift_m;
  plant.chassis.cog_to_rear_m += m.cog_forward_shift_m;
  plant.chassis.footprint_front_m -= m.cog_forward_shift_m;
  plant.chassis.footprint_rear_m += m.cog_forward_shift_m;
  return plant;
}

}  // namespace kart::sim
