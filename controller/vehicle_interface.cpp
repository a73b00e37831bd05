#include "controller/vehicle_interface.h"

#include <algorithm>
#include <cmath>

namespace kart {

CommandLimits commandLimitsOf(const KartParams& params) {
  return {-params.drive.max_braking_mps2, params.drive.max_acceleration_cmd_mps2,
          params.steering.column_max_rad, params.drive.max_torque_vectoring_mps2};
}

bool isFinite(const Observation& o) {
  return std::isfinite(o.time) && std::isfinite(o.x) && std::isfinite(o.y) &&
         std::isfinite(o.yaw) && std::isfinite(o.vx) && std::isfinite(o.vy) &&
         std::isfinite(o.yaw_rate) && std::isfinite(o.ax) && std::isfinite(o.ay);
}

bool isFinite(const Command& c) {
  return std::isfinite(c.acc) && std::isfinite(c.steer) && std::isfinite(c.tv);
}

Command safeCommand(const Command& requested, const Command& previous, const CommandLimits& limits,
                    CommandCheck* check) {
  if (!isFinite(requested)) {
    if (check != nullptr) *check = CommandCheck::kRejected;
    return previous;
  }
  const Command clamped{std::clamp(requested.acc, limits.acc_min, limits.acc_max),
                        std::clamp(requested.steer, -limits.steer_max, limits.steer_max),
                        std::clamp(requested.tv, -limits.tv_max, limits.tv_max)};
  if (check != nullptr) {
    const bool changed = clamped.acc != requested.acc || clamped.steer != requested.steer ||
                         clamped.tv != requested.tv;
    *check = changed ? CommandCheck::kClamped : CommandCheck::kAccepted;
  }
  return clamped;
}

}  // namespace kart
