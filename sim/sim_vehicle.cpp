#include "sim/sim_vehicle.h"

#include <charconv>
#include <cmath>
#include <ostream>

#include "common/atomic_file.h"

namespace kart::sim {

std::string_view toString(SimStatus status) {
  switch (status) {
    case SimStatus::kRunning:
      return "running";
    case SimStatus::kDiverged:
      return "diverged";
    case SimStatus::kRolledOver:
      return "rolled_over";
    case SimStatus::kOffTrack:
      return "off_track";
  }
  return "unknown";
}

SimVehicle::SimVehicle(const KartParams& nominal, const SimConfig& config, const StartState& start,
                       const Track* track)
    : config_(config),
      plant_(nominal, config, start),
      sensors_(config.sensors, config.physics_rate_hz, plant_.state()),
      track_(track),
      limits_(commandLimitsOf(nominal)) {
  if (config.log_rate_hz > 0.0) {
    log_period_steps_ = std::lround(config.physics_rate_hz / config.log_rate_hz);
  }
  // Track edges are checked at 100 Hz (or every step if the physics is slower).
  check_period_steps_ = std::max(1L, std::lround(config.physics_rate_hz / 100.0));
  if (log_period_steps_ > 0) log_.push_back({command_, read(), plant_.state(), phase_});
}

Observation SimVehicle::read() { return sensors_.observation(time()); }

void SimVehicle::send(const Command& command) {
  CommandCheck check = CommandCheck::kAccepted;
  command_ = safeCommand(command, command_, limits_, &check);
  switch (check) {
    case CommandCheck::kAccepted:
      ++counts_.accepted;
      break;
    case CommandCheck::kClamped:
      ++counts_.clamped;
      break;
    case CommandCheck::kRejected:
      ++counts_.rejected;
      break;
  }
  plant_.setCommand(command_);
}

double SimVehicle::time() const { return plant_.state().time; }

void SimVehicle::waitUntil(double t) {
  // Half a step of slack: a clock that reads t within rounding has reached it.
  const double slack = 0.5 * plant_.stepSeconds();
  while (status_ == SimStatus::kRunning && time() < t - slack) stepOnce();
  if (status_ == SimStatus::kRunning) status_time_ = time();
}

void SimVehicle::followSchedule() {
  if (config_.mismatch_schedule.empty()) return;
  const double t = time();
  const int phase = mismatchPhaseAt(config_, t);
  if (phase == 0) return;
  const MismatchPhase& now = config_.mismatch_schedule[static_cast<std::size_t>(phase - 1)];
  const bool ramping = t < now.from_s + now.ramp_s;
  if (phase == phase_ && !ramping && !ramping_) return;
  plant_.setMismatch(mismatchAt(config_, t));
  phase_ = phase;
  ramping_ = ramping;
}

void SimVehicle::stepOnce() {
  followSchedule();
  plant_.step();
  ++step_;
  sensors_.update(plant_.state(), step_);
  checkStatus();
  if (log_period_steps_ > 0 && step_ % log_period_steps_ == 0) {
    log_.push_back({command_, read(), plant_.state(), phase_});
  }
}

void SimVehicle::checkStatus() {
  const PlantState& s = plant_.state();
  SimStatus status = SimStatus::kRunning;
  const double speed = std::hypot(s.vx, s.vy);
  // z of the body's up axis: cos(tilt) = cos(roll) cos(pitch), whatever the Euler branch.
  const double up_z = std::cos(s.roll) * std::cos(s.pitch);
  if (!std::isfinite(s.x) || !std::isfinite(s.y) || !std::isfinite(s.z) || !std::isfinite(speed) ||
      !std::isfinite(s.yaw_rate) || !std::isfinite(up_z) ||
      speed > config_.termination.max_speed_m_per_s || s.z > config_.termination.max_height_m) {
    status = SimStatus::kDiverged;
  } else if (up_z < std::cos(config_.termination.max_tilt_rad)) {
    status = SimStatus::kRolledOver;
  } else if (track_ != nullptr && step_ % check_period_steps_ == 0) {
    const Pose2 pose{s.x, s.y, s.yaw};
    const FrenetPose frenet = track_s_ ? track_->toFrenet(pose, *track_s_) : track_->toFrenet(pose);
    track_s_ = frenet.s;
    const double margin = config_.termination.off_track_margin_m;
    if (frenet.e_y > track_->widthLeft(frenet.s) + margin ||
        -frenet.e_y > track_->widthRight(frenet.s) + margin) {
      status = SimStatus::kOffTrack;
    }
  }
  if (status != SimStatus::kRunning) {
    status_ = status;
    status_time_ = time();
  }
}

const std::vector<std::string>& simLogColumns() {
  static const std::vector<std::string> columns = {"t",
                                                   "x",
                                                   "y",
                                                   "yaw",
                                                   "vx",
                                                   "vy",
                                                   "yaw_rate",
                                                   "ax",
                                                   "ay",
                                                   "acc_cmd",
                                                   "beta_cmd",
                                                   "tv_cmd",
                                                   "beta",
                                                   "delta",
                                                   "torque_left_nm",
                                                   "torque_right_nm",
                                                   "brake_force_n",
                                                   "true_x",
                                                   "true_y",
                                                   "true_yaw",
                                                   "true_vx",
                                                   "true_vy",
                                                   "true_yaw_rate",
                                                   "true_dvx_dt",
                                                   "true_dvy_dt",
                                                   "true_dyaw_rate_dt",
                                                   "true_ax",
                                                   "true_ay",
                                                   "z",
                                                   "roll",
                                                   "pitch",
                                                   "fz_front",
                                                   "fz_rear_left",
                                                   "fz_rear_right",
                                                   "alpha_front",
                                                   "alpha_rear_left",
                                                   "alpha_rear_right",
                                                   "kappa_front",
                                                   "kappa_rear_left",
                                                   "kappa_rear_right",
                                                   "fx_front",
                                                   "fx_rear_left",
                                                   "fx_rear_right",
                                                   "fy_front",
                                                   "fy_rear_left",
                                                   "fy_rear_right",
                                                   "plant_phase"};
  return columns;
}

namespace {

/// Shortest text that reads back to the same double (so logs compare bit for bit).
void writeNumber(std::ostream& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.write(buffer, result.ptr - buffer);
}

}  // namespace

void writeSimLog(const std::string& path, const std::vector<SimLogRow>& rows) {
  writeFileAtomically(path, [&rows](std::ostream& out) {
    const auto& columns = simLogColumns();
    for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
    out << '\n';
    for (const SimLogRow& r : rows) {
      const PlantState& s = r.truth;
      const Observation& m = r.measured;
      const double values[] = {s.time,
                               m.x,
                               m.y,
                               m.yaw,
                               m.vx,
                               m.vy,
                               m.yaw_rate,
                               m.ax,
                               m.ay,
                               r.command.acc,
                               r.command.steer,
                               r.command.tv,
                               s.column_angle_rad,
                               s.wheel_angle_rad,
                               s.motor_torque_left_nm,
                               s.motor_torque_right_nm,
                               s.brake_force_n,
                               s.x,
                               s.y,
                               s.yaw,
                               s.vx,
                               s.vy,
                               s.yaw_rate,
                               s.dvx_dt,
                               s.dvy_dt,
                               s.dyaw_rate_dt,
                               s.imu_ax,
                               s.imu_ay,
                               s.z,
                               s.roll,
                               s.pitch,
                               s.wheels[kFront].normal_load_n,
                               s.wheels[kRearLeft].normal_load_n,
                               s.wheels[kRearRight].normal_load_n,
                               s.wheels[kFront].slip_angle_rad,
                               s.wheels[kRearLeft].slip_angle_rad,
                               s.wheels[kRearRight].slip_angle_rad,
                               s.wheels[kFront].slip_ratio,
                               s.wheels[kRearLeft].slip_ratio,
                               s.wheels[kRearRight].slip_ratio,
                               s.wheels[kFront].force_longitudinal_n,
                               s.wheels[kRearLeft].force_longitudinal_n,
                               s.wheels[kRearRight].force_longitudinal_n,
                               s.wheels[kFront].force_lateral_n,
                               s.wheels[kRearLeft].force_lateral_n,
                               s.wheels[kRearRight].force_lateral_n};
      static_assert(sizeof(values) / sizeof(double) == 46);
      for (std::size_t i = 0; i < std::size(values); ++i) {
        if (i) out << ',';
        writeNumber(out, values[i]);
      }
      out << ',' << r.plant_phase << '\n';
    }
  });
}

}  // namespace kart::sim
