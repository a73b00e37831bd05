#pragma once
// The plant: a Bullet rigid-body kart on three ray-cast wheels (one steered front wheel on
// the centre line, two driven rear wheels), with spring-damper suspension, spinning wheels,
// Magic Formula tyres, the motor controller and the steer-by-wire column. Bullet (double
// precision) integrates the chassis; everything Bullet is hidden behind this header.
//
// Frames: world x, y on the ground, z up; body x forward, y left, z up. "Planar" body
// quantities (vx, vy, yaw_rate) are those of the yaw-aligned horizontal frame, the frame of
// the nominal model.

#include <array>
#include <memory>

#include "controller/vehicle_interface.h"
#include "models/kart_params.h"
#include "sim/sim_config.h"
#include "sim/tyre.h"
#include "tracks/track.h"

namespace kart::sim {

/// The three wheels, in the order of every per-wheel array.
enum WheelIndex : int { kFront = 0, kRearLeft = 1, kRearRight = 2 };
inline constexpr int kWheelCount = 3;

/// One wheel at the end of a physics step.
struct WheelState {
  bool in_contact = false;
  double normal_load_n = 0.0;         ///< along the ground normal [N]
  double slip_angle_rad = 0.0;        ///< transient slip angle [rad]
  double slip_ratio = 0.0;            ///< transient slip ratio [-]
  double spin_rad_per_s = 0.0;        ///< wheel angular speed [rad/s]
  double force_longitudinal_n = 0.0;  ///< tyre force along the wheel [N]
  double force_lateral_n = 0.0;       ///< tyre force across the wheel, left positive [N]
  double compression_m = 0.0;         ///< suspension compression from the rest length [m]
};

/// The true state of the plant at the end of a physics step (the ground truth).
struct PlantState {
  double time = 0.0;                          ///< [s]
  double x = 0.0, y = 0.0, z = 0.0;           ///< CoG, world [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  ///< Tait-Bryan z-y-x angles [rad]
  double vx = 0.0, vy = 0.0;                  ///< CoG velocity, planar body frame [m/s]
  double yaw_rate = 0.0;                      ///< world z angular velocity [rad/s]
  double dvx_dt = 0.0, dvy_dt = 0.0;          ///< derivatives of vx, vy over the last step [m/s^2]
  double dyaw_rate_dt = 0.0;  ///< derivative of yaw_rate over the last step [rad/s^2]
  double ax = 0.0, ay = 0.0;  ///< CoG acceleration, planar body frame, no gravity [m/s^2]
  double imu_ax = 0.0, imu_ay = 0.0, imu_az = 0.0;  ///< specific force, chassis frame [m/s^2]
  double column_angle_rad = 0.0;       ///< steering column beta after the actuator [rad]
  double wheel_angle_rad = 0.0;        ///< front wheel angle delta [rad]
  double motor_torque_left_nm = 0.0;   ///< rear left motor [N m]
  double motor_torque_right_nm = 0.0;  ///< rear right motor [N m]
  double brake_force_n = 0.0;          ///< total friction-brake force asked for [N]
  std::array<WheelState, kWheelCount> wheels{};
};

/// Where and how fast the kart starts: on the ground, suspension at its static compression,
/// wheels rolling.
struct StartState {
  Pose2 pose;                  ///< CoG, world frame
  double speed_m_per_s = 0.0;  ///< forward speed
};

/// The Bullet kart. Not copyable; one per run.
class KartPlant {
 public:
  /// A plant of `nominal` with `config.mismatch` applied, at `start`. Throws InputError if
  /// the config cannot be simulated.
  KartPlant(const KartParams& nominal, const SimConfig& config, const StartState& start);
  ~KartPlant();
  KartPlant(const KartPlant&) = delete;
  KartPlant& operator=(const KartPlant&) = delete;

  /// What the low-level controllers track from now on. Expects a safe command (finite,
  /// within the limits; see safeCommand).
  void setCommand(const Command& command);
  /// Advances one physics step.
  void step();
  /// The true state after the last step.
  const PlantState& state() const;
  /// The physics step [s].
  double stepSeconds() const;
  /// The plant's own parameters (nominal with the mismatch applied).
  const KartParams& params() const;
  /// The tyre of `wheel` (kFront, kRearLeft, kRearRight) as simulated now: its friction
  /// ellipse bounds the wheel's force (PlantState::wheels) at its load.
  const TyreModel& tyre(int wheel) const;
  /// The kart's mechanical energy now [J]: the chassis's translational and rotational
  /// kinetic energy, the wheels' spin energy, gravity's potential (CoG height above the
  /// ground) and the energy in the suspension springs and bump stops (at the compressions of
  /// the last step). Without drive it never grows: tyres, dampers, brakes and drag take it.
  double mechanicalEnergy() const;
  /// The power the motors put into the rear wheels in the last step [W]: torque times spin.
  double drivePower() const;
  /// Makes the plant the nominal kart with `mismatch` from now on (a plant that changes
  /// during a run): masses, inertia, tyres and the CoG's place in the body. The motion
  /// carries over; a CoG shift moves the CoG, not the body. Throws InputError for a
  /// mismatch that makes no kart.
  void setMismatch(const MismatchConfig& mismatch);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace kart::sim
