#include "models/spatial_dynamics.h"

#include <cmath>

namespace kart {
namespace {

/// The kinematic terms of dx/ds at one point that derivative() and derivativeAlong() share.
struct Kinematics {
  Kinematics(double curvature, const StateVector& x, const InputVector& u,
             const AccelerationOutput& a)
      : kappa(curvature),
        cos_e(std::cos(x(kEpsi))),
        sin_e(std::sin(x(kEpsi))),
        scale(1.0 / (1.0 - curvature * x(kEy))),
        forward(x(kVx) * cos_e - x(kVy) * sin_e),
        s_dot(forward * scale),
        ds_dt(1.0 / s_dot) {
    xdot << x(kAcc), a(0), a(1), x(kYawRate) - kappa * s_dot, x(kVx) * sin_e + x(kVy) * cos_e,
        u(kDAcc), u(kDSteer), u(kDTv), 1.0;
  }
  double kappa, cos_e, sin_e;
  double scale;    ///< 1 / (1 - kappa e_y)
  double forward;  ///< vx cos e_psi - vy sin e_psi
  double s_dot, ds_dt;
  StateVector xdot;  ///< the time derivative
};

}  // namespace

AccelerationInput accelerationInputOf(const StateVector& x) {
  AccelerationInput input;
  for (int i = 0; i < 6; ++i) input(i) = x(kAccelerationInputStates[i]);
  return input;
}

SpatialDynamics::SpatialDynamics(const AccelerationModel& model, const Track& track)
    : model_(model), track_(track) {}

ArcPoint SpatialDynamics::at(double s) const { return {s, track_.curvature(s)}; }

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

StateVector SpatialDynamics::derivative(const ArcPoint& p, const StateVector& x,
                                        const InputVector& u, StateJacobian* dx,
                                        InputJacobian* du) const {
  const bool with_jacobian = dx != nullptr && du != nullptr;
  AccelerationJacobian a_jacobian;
  const AccelerationOutput a =
      model_.evaluate(accelerationInputOf(x), with_jacobian ? &a_jacobian : nullptr);
  const Kinematics q(p.curvature, x, u, a);
  const double kappa = q.kappa, cos_e = q.cos_e, sin_e = q.sin_e, scale = q.scale;
  const double s_dot = q.s_dot, ds_dt = q.ds_dt;
  const StateVector& xdot = q.xdot;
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
    f_x(kVy, kAccelerationInputStates[i]) = a_jacobian(0, i);
    f_x(kYawRate, kAccelerationInputStates[i]) = a_jacobian(1, i);
  }
  f_x.row(kEpsi) = -kappa * ds_dot;
  f_x(kEpsi, kYawRate) += 1.0;
  f_x(kEy, kVx) = sin_e;
  f_x(kEy, kVy) = cos_e;
  f_x(kEy, kEpsi) = q.forward;
  f_u(kAcc, kDAcc) = 1.0;
  f_u(kSteer, kDSteer) = 1.0;
  f_u(kTv, kDTv) = 1.0;

  // dx/ds = xdot / s_dot: d/dz = f_z / s_dot - xdot (d s_dot/dz) / s_dot^2.
  *dx = f_x * ds_dt - (xdot * ds_dt * ds_dt) * ds_dot;
  *du = f_u * ds_dt;
  return xdot * ds_dt;
}

StateVector SpatialDynamics::derivativeAlong(const ArcPoint& p, const StateVector& x,
                                             const InputVector& u, const Sensitivity& z,
                                             Sensitivity& k) const {
  AccelerationJacobian a_jacobian;
  const AccelerationOutput a = model_.evaluate(accelerationInputOf(x), &a_jacobian);
  const Kinematics q(p.curvature, x, u, a);
  const double kappa = q.kappa, cos_e = q.cos_e, sin_e = q.sin_e, scale = q.scale;
  const double forward = q.forward, s_dot = q.s_dot, ds_dt = q.ds_dt;
  const StateVector& xdot = q.xdot;

  // d s_dot / dx along z (its four non-zero entries, as in derivative()).
  using Column = Eigen::Matrix<double, kStateSize + kInputSize, 1>;
  const Column s_dot_along =
      scale * (cos_e * z.col(kVx) - sin_e * z.col(kVy) +
               (-x(kVx) * sin_e - x(kVy) * cos_e) * z.col(kEpsi) + s_dot * kappa * z.col(kEy));
  // The time derivative's Jacobian F along z, row by row (rows kAcc..kTime are zero: the
  // commands' rates are inputs, time's rate is 1), then dx/ds = xdot / s_dot:
  // k = F z / s_dot - (xdot / s_dot^2) (d s_dot along z).
  const double c = ds_dt * ds_dt;
  k.col(kVx) = ds_dt * z.col(kAcc);
  Column vy_rate = a_jacobian(0, 0) * z.col(kVx);
  Column yaw_rate_rate = a_jacobian(1, 0) * z.col(kVx);
  for (int i = 1; i < 6; ++i) {
    vy_rate += a_jacobian(0, i) * z.col(kAccelerationInputStates[i]);
    yaw_rate_rate += a_jacobian(1, i) * z.col(kAccelerationInputStates[i]);
  }
  k.col(kVy) = ds_dt * vy_rate;
  k.col(kYawRate) = ds_dt * yaw_rate_rate;
  k.col(kEpsi) = ds_dt * (z.col(kYawRate) - kappa * s_dot_along);
  k.col(kEy) = ds_dt * (sin_e * z.col(kVx) + cos_e * z.col(kVy) + forward * z.col(kEpsi));
  for (int i = kAcc; i <= kTime; ++i) k.col(i).setZero();
  for (int i = 0; i < kStateSize; ++i) k.col(i) -= (c * xdot(i)) * s_dot_along;
  // f_u: the commands' rates.
  k(kStateSize + kDAcc, kAcc) += ds_dt;
  k(kStateSize + kDSteer, kSteer) += ds_dt;
  k(kStateSize + kDTv, kTv) += ds_dt;
  return xdot * ds_dt;
}

}  // namespace kart
