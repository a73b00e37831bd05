#include "models/kart_params.h"

#include <algorithm>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateKartParams(const KartParams& p, const std::string& source) {
  checkRanges(p, source);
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
