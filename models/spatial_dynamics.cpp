#include "models/spatial_dynamics.h"

#include <cmath>

namespace kart {
namespace {

/// Where each model input sits in the state.
constexpr int kInputInState[6] = {kVx, kVy, kYawRate, kAcc, kSteer, kTv};

}  // namespace

AccelerationInput accelerationInputOf(const StateVector& x) {
  AccelerationInput input;
  for (int i = 0; i < 6; ++i) input(i) = x(kInputInState[i]);
  return input;
}

SpatialDynamics::SpatialDynamics(const AccelerationModel& model, const Track& track)
    : model_(model), track_(track) {}

double SpatialDynamics::progressRate(double s, const StateVector& x) const {
  const double kappa = track_.curvature(s);
  return (x(kVx) * std::cos(x(kEpsi)) - x(kVy) * std::sin(x(kEpsi))) / (1.0 - kappa * x(kEy));
}

StateVector SpatialDynamics::timeDerivative(double s, const StateVector& x,
                                            const InputVector& u) const {
  const AccelerationOutput a = model_.evaluate(accelerationInputOf(x));
  const double kappa = track_.curvature(s);
  const double s_dot = progressRate(s, x);
  StateVector xdot;
  xdot << x(kAcc), a(0), a(1), x(kYawRate) - kappa * s_dot,
      x(kVx) * std::sin(x(kEpsi)) + x(kVy) * std::cos(x(kEpsi)), u(kDAcc), u(kDSteer), u(kDTv), 1.0;
  return xdot;
}

StateVector SpatialDynamics::derivative(double s, const StateVector& x, const InputVector& u,
                                        StateJacobian* dx, InputJacobian* du) const {
  const bool with_jacobian = dx != nullptr && du != nullptr;
  AccelerationJacobian a_jacobian;
  const AccelerationOutput a =
      model_.evaluate(accelerationInputOf(x), with_jacobian ? &a_jacobian : nullptr);
  const double kappa = track_.curvature(s);
  const double cos_e = std::cos(x(kEpsi)), sin_e = std::sin(x(kEpsi));
  const double scale = 1.0 / (1.0 - kappa * x(kEy));
  const double s_dot = (x(kVx) * cos_e - x(kVy) * sin_e) * scale;
  const double ds_dt = 1.0 / s_dot;

  StateVector xdot;
  xdot << x(kAcc), a(0), a(1), x(kYawRate) - kappa * s_dot, x(kVx) * sin_e + x(kVy) * cos_e,
      u(kDAcc), u(kDSteer), u(kDTv), 1.0;
  if (!with_jacobian) return xdot * ds_dt;

  // d s_dot / d x.
  Eigen::Matrix<double, 1, kStateSize> ds_dot = Eigen::Matrix<double, 1, kStateSize>::Zero();
  ds_dot(kVx) = cos_e * scale;
  ds_dot(kVy) = -sin_e * scale;
  ds_dot(kEpsi) = (-x(kVx) * sin_e - x(kVy) * cos_e) * scale;
  ds_dot(kEy) = s_dot * kappa * scale;

  // d xdot / d x and d xdot / d u.
  StateJacobian f_x = StateJacobian::Zero();
  InputJacobian f_u = InputJacobian::Zero();
  f_x(kVx, kAcc) = 1.0;
  for (int i = 0; i < 6; ++i) {
    f_x(kVy, kInputInState[i]) = a_jacobian(0, i);
    f_x(kYawRate, kInputInState[i]) = a_jacobian(1, i);
  }
  f_x.row(kEpsi) = -kappa * ds_dot;
  f_x(kEpsi, kYawRate) += 1.0;
  f_x(kEy, kVx) = sin_e;
  f_x(kEy, kVy) = cos_e;
  f_x(kEy, kEpsi) = x(kVx) * cos_e - x(kVy) * sin_e;
  f_u(kAcc, kDAcc) = 1.0;
  f_u(kSteer, kDSteer) = 1.0;
  f_u(kTv, kDTv) = 1.0;

  // dx/ds = xdot / s_dot: d/dz = f_z / s_dot - xdot (d s_dot/dz) / s_dot^2.
  *dx = f_x * ds_dt - (xdot * ds_dt * ds_dt) * ds_dot;
  *du = f_u * ds_dt;
  return xdot * ds_dt;
}

}  // namespace kart
