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
  const double ratio = physics_rate / rate;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9) {
    throw InputError(source, 0, field,
                     "must divide the physics rate " + Range::number(physics_rate) + " Hz");
  }
}

/// Pointers to a visitable struct's double fields, in the order it visits them.
struct DoubleFields {
  std::array<double*, 16> fields{};
  std::size_t count = 0;
  template <class T>
  void operator()(const char* /*key*/, T& field, const char* /*doc*/,
                  std::optional<Range> /*range*/ = std::nullopt) {
    if constexpr (std::is_same_v<T, double>) fields.at(count++) = &field;
  }
};

}  // namespace

void validateSimConfig(const SimConfig& c, const std::string& source) {
  checkRanges(c, source);
  if (c.log_rate_hz != 0.0) requireDivisor(c.log_rate_hz, c.physics_rate_hz, source, "log_rate_hz");
  requireDivisor(c.sensors.pose.rate_hz, c.physics_rate_hz, source, "sensors.pose.rate_hz");
  requireDivisor(c.sensors.velocity.rate_hz, c.physics_rate_hz, source, "sensors.velocity.rate_hz");
  requireDivisor(c.sensors.imu.rate_hz, c.physics_rate_hz, source, "sensors.imu.rate_hz");
  double earliest = 0.0;  // the next phase's from_s at least
  for (std::size_t i = 0; i < c.mismatch_schedule.size(); ++i) {
    const MismatchPhase& phase = c.mismatch_schedule[i];
    if (phase.from_s < earliest) {
      throw InputError(source, 0, "mismatch_schedule[" + std::to_string(i) + "].from_s",
                       "overlaps the phase before (starts before its from_s + ramp_s = " +
                           Range::number(earliest) + " s)");
    }
    earliest = phase.from_s + phase.ramp_s;
  }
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
