#include "models/kart_params.h"

#include <algorithm>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateKartParams(const KartParams& p, const std::string& source) {
  requirePositive(p.chassis.mass_kg, source, "chassis.mass_kg");
  requirePositive(p.chassis.yaw_inertia_kgm2, source, "chassis.yaw_inertia_kgm2");
  requirePositive(p.chassis.cog_to_front_m, source, "chassis.cog_to_front_m");
  requirePositive(p.chassis.cog_to_rear_m, source, "chassis.cog_to_rear_m");
  requirePositive(p.chassis.half_track_front_m, source, "chassis.half_track_front_m");
  requirePositive(p.chassis.half_track_rear_m, source, "chassis.half_track_rear_m");
  requirePositive(p.chassis.cog_height_m, source, "chassis.cog_height_m");
  requirePositive(p.chassis.footprint_front_m, source, "chassis.footprint_front_m");
  requirePositive(p.chassis.footprint_rear_m, source, "chassis.footprint_rear_m");
  requirePositive(p.chassis.half_width_m, source, "chassis.half_width_m");
  requirePositive(p.wheels.radius_front_m, source, "wheels.radius_front_m");
  requirePositive(p.wheels.radius_rear_m, source, "wheels.radius_rear_m");
  for (const auto& [name, tyre] :
       {std::pair{"tyre_front", p.tyre_front}, std::pair{"tyre_rear", p.tyre_rear}}) {
    requirePositive(tyre.b, source, std::string(name) + ".b");
    requirePositive(tyre.c, source, std::string(name) + ".c");
    requirePositive(tyre.d, source, std::string(name) + ".d");
    if (tyre.e > 1.0) throw InputError(source, 0, std::string(name) + ".e", "must be <= 1");
  }
  requirePositive(p.steering.column_max_rad, source, "steering.column_max_rad");
  requirePositive(p.steering.wheel_max_rad, source, "steering.wheel_max_rad");
  // The steering map must rise over the column's range (d delta / d beta > 0).
  const double slope_at_max = p.steering.map_linear + 3.0 * p.steering.map_cubic *
                                                          p.steering.column_max_rad *
                                                          p.steering.column_max_rad;
  if (!(p.steering.map_linear > 0.0) || !(slope_at_max > 0.0)) {
    throw InputError(source, 0, "steering.map_cubic",
                     "the map delta(beta) must rise over |beta| <= column_max_rad");
  }
  if (p.drive.max_acceleration_coefficients.size() != 4) {
    throw InputError(source, 0, "drive.max_acceleration_coefficients",
                     "expected 4 coefficients c0..c3");
  }
  requirePositive(p.drive.motor_power_w, source, "drive.motor_power_w");
  requirePositive(p.drive.motor_torque_nm, source, "drive.motor_torque_nm");
  requirePositive(p.drive.max_braking_mps2, source, "drive.max_braking_mps2");
  requirePositive(p.drive.max_acceleration_cmd_mps2, source, "drive.max_acceleration_cmd_mps2");
  requirePositive(p.drive.max_torque_vectoring_mps2, source, "drive.max_torque_vectoring_mps2");
  if (!(p.drive.brake_front_share >= 0.0 && p.drive.brake_front_share <= 1.0)) {
    throw InputError(source, 0, "drive.brake_front_share", "must lie in [0, 1]");
  }
}

KartParams loadKartParams(const std::string& path) {
  KartParams params;
  loadConfigFile(path, params);
  validateKartParams(params, path);
  return params;
}

double wheelAngleOfColumn(const SteeringParams& steering, double beta) {
  return steering.map_linear * beta + steering.map_cubic * beta * beta * beta;
}

double maxForwardAcceleration(const KartParams& params, double v) {
  const std::vector<double>& c = params.drive.max_acceleration_coefficients;
  const double speed = std::max(0.0, v);
  const double fitted = c[0] + speed * (c[1] + speed * (c[2] + speed * c[3]));
  // Two motors' power over mass and speed; it bounds the fit where that rises again.
  const double power_limited =
      speed > 0.0 ? 2.0 * params.drive.motor_power_w / (params.chassis.mass_kg * speed) : fitted;
  return std::max(0.0, std::min(fitted, power_limited));
}

}  // namespace kart
