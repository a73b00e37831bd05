#pragma once
// The vehicle interface: all the controller sees of the world. The Bullet simulator, a
// network peer and the ROS adapter of the real kart implement it, so one controller runs
// unchanged against each (no middleware inside the controller).

#include <cstdint>

#include "models/kart_params.h"

namespace kart {

/// What the kart's sensors and state estimator report at one instant. World frame: x east,
/// y north, yaw counter-clockwise from +x. Body frame: x forward, y left, z up.
struct Observation {
  double time = 0.0;      ///< measurement time [s] on the vehicle's clock
  double x = 0.0;         ///< position, world frame [m]
  double y = 0.0;         ///< position, world frame [m]
  double yaw = 0.0;       ///< heading [rad]
  double vx = 0.0;        ///< longitudinal velocity, body frame [m/s]
  double vy = 0.0;        ///< lateral velocity, body frame [m/s]
  double yaw_rate = 0.0;  ///< [rad/s], counter-clockwise positive
  double ax = 0.0;        ///< IMU longitudinal acceleration at the CoG, body frame [m/s^2]
  double ay = 0.0;        ///< IMU lateral acceleration at the CoG, body frame [m/s^2]
};

/// What the controller commands: the kart's low-level interface (its motor controller
/// tracks `acc`, the steer-by-wire column tracks `steer`).
struct Command {
  double acc = 0.0;    ///< commanded longitudinal acceleration [m/s^2]
  double steer = 0.0;  ///< steering-column angle beta [rad], positive left
  double tv = 0.0;     ///< torque-vectoring acceleration [m/s^2]: rear wheels get acc +- tv/2
};

/// The actuator ranges a command must respect (from the kart parameters).
struct CommandLimits {
  double acc_min = -4.2;   ///< strongest braking [m/s^2]
  double acc_max = 2.0;    ///< strongest drive request [m/s^2]
  double steer_max = 0.5;  ///< |beta| at most [rad]
  double tv_max = 1.7;     ///< |tv| at most [m/s^2]
};

/// The command limits of a kart: acc in [-max_braking, max_acceleration_cmd], |steer| up to
/// the column's range, |tv| up to the torque-vectoring cap.
CommandLimits commandLimitsOf(const KartParams& params);

/// The world as the controller sees it. Time advances only through `waitUntil`: in the
/// simulator it steps the physics, on the kart it sleeps.
class VehicleInterface {
 public:
  virtual ~VehicleInterface() = default;
  /// The latest observation (the freshest of each sensor, resampled to one instant).
  virtual Observation read() = 0;
  /// Sends a command; it holds until the next one.
  virtual void send(const Command& command) = 0;
  /// The vehicle's clock [s].
  virtual double time() const = 0;
  /// Returns once the vehicle's clock has reached `t` [s].
  virtual void waitUntil(double t) = 0;
};

/// True if every field of the observation is a finite number.
bool isFinite(const Observation& observation);
/// True if every field of the command is a finite number.
bool isFinite(const Command& command);

/// How a raw command was made safe to send.
enum class CommandCheck : std::uint8_t {
  kAccepted,  ///< within the limits, sent as is
  kClamped,   ///< out of range, clamped to the limits
  kRejected,  ///< NaN or infinite: the previous command is held instead
};

/// The command to send for `requested`, given the `previous` one sent: non-finite requests
/// are rejected (the previous command holds); out-of-range ones are clamped field by field.
/// `check` (optional) says which happened.
Command safeCommand(const Command& requested, const Command& previous, const CommandLimits& limits,
                    CommandCheck* check = nullptr);

}  // namespace kart
