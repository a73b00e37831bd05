#pragma once
// The kart in space (docs/method.md, step 5): state and input of the OCP and their derivative
// with respect to arc length s along the track's centre line, wrapping any acceleration
// model.
//
//   x = [vx, vy, yaw_rate, e_psi, e_y, acc_cmd, steer, tv, t]
//   u = [d acc_cmd, d steer, d tv, eta]        (command rates [1/s]; eta a track slack [m])
//   xdot = [acc_cmd, dvy/dt, d yaw_rate/dt, yaw_rate - kappa s_dot, vx sin e_psi + vy cos e_psi,
//           d acc_cmd, d steer, d tv, 1]
//   s_dot = (vx cos e_psi - vy sin e_psi) / (1 - kappa e_y),   dx/ds = xdot / s_dot

#include <Eigen/Core>

#include "models/acceleration_model.h"
#include "tracks/track.h"

namespace kart {

inline constexpr int kStateSize = 9;
inline constexpr int kInputSize = 4;
using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using InputVector = Eigen::Matrix<double, kInputSize, 1>;
using StateJacobian = Eigen::Matrix<double, kStateSize, kStateSize>;
using InputJacobian = Eigen::Matrix<double, kStateSize, kInputSize>;

/// Indices into StateVector.
enum StateIndex : int {
  kVx = 0,       ///< [m/s]
  kVy = 1,       ///< [m/s]
  kYawRate = 2,  ///< [rad/s]
  kEpsi = 3,     ///< heading error to the centre line [rad]
  kEy = 4,       ///< lateral offset from the centre line, left positive [m]
  kAcc = 5,      ///< commanded acceleration [m/s^2]
  kSteer = 6,    ///< steering-column angle [rad]
  kTv = 7,       ///< torque vectoring [m/s^2]
  kTime = 8,     ///< time since the start of the horizon [s]
};

/// Indices into InputVector.
enum InputIndex : int {
  kDAcc = 0,    ///< d acc_cmd / dt [m/s^3]
  kDSteer = 1,  ///< d steer / dt [rad/s]
  kDTv = 2,     ///< d tv / dt [m/s^3]
  kSlack = 3,   ///< eta: slack of the track constraint [m]
};

/// Where each model input (AccelerationInputIndex order) sits in the state.
inline constexpr int kAccelerationInputStates[6] = {kVx, kVy, kYawRate, kAcc, kSteer, kTv};

/// The model input of a state: [vx, vy, yaw_rate, acc_cmd, steer, tv].
AccelerationInput accelerationInputOf(const StateVector& x);

/// dx/ds of the kart along a track, for one acceleration model. Holds references: the model
/// and the track must outlive it.
/// A point of the track's centre line as the dynamics need it: its arc length [m] and
/// curvature [1/m]. An integrator that visits one s in several stages (RK4: the midpoint
/// twice, each step's end as the next one's start) looks the curvature up once.
struct ArcPoint {
  double s = 0.0;
  double curvature = 0.0;
};

class SpatialDynamics {
 public:
  SpatialDynamics(const AccelerationModel& model, const Track& track);

  /// The centre line's point at arc length s.
  ArcPoint at(double s) const;

  /// The time derivative xdot at arc length s (curvature kappa(s)).
  StateVector timeDerivative(double s, const StateVector& x, const InputVector& u) const;

  /// The progress rate s_dot [m/s] at arc length s.
  double progressRate(double s, const StateVector& x) const;

  /// dx/ds at arc length s; with non-null `dx` and `du` also its Jacobians (analytic, the
  /// acceleration model's own Jacobian inside).
  StateVector derivative(const ArcPoint& p, const StateVector& x, const InputVector& u,
                         StateJacobian* dx = nullptr, InputJacobian* du = nullptr) const;
  /// The same at arc length s.
  StateVector derivative(double s, const StateVector& x, const InputVector& u,
                         StateJacobian* dx = nullptr, InputJacobian* du = nullptr) const {
    return derivative(at(s), x, u, dx, du);
  }

  /// Sensitivities of a state with respect to (x0, u0), transposed: row i of Z = [dz/dx0,
  /// dz/du0] (9 x 13) is column i here, so that combining state rows is adding columns.
  using Sensitivity = Eigen::Matrix<double, kStateSize + kInputSize, kStateSize>;
  /// dx/ds at arc length s, and into `k` the sensitivity of dx/ds along `z`:
  /// k = (f_x Z + [0, f_u])' with Z = z'. The same numbers as derivative()'s Jacobians
  /// times Z, without the dense 9 x 9 product: f_x is the model's two rows, three kinematic
  /// rows and a rank-one term of the progress rate, so k takes about a third of the
  /// multiply-adds (the RK4 shooting's sensitivities, four per step).
  StateVector derivativeAlong(const ArcPoint& p, const StateVector& x, const InputVector& u,
                              const Sensitivity& z, Sensitivity& k) const;
  /// The same at arc length s.
  StateVector derivativeAlong(double s, const StateVector& x, const InputVector& u,
                              const Sensitivity& z, Sensitivity& k) const {
    return derivativeAlong(at(s), x, u, z, k);
  }

  const AccelerationModel& model() const { return model_; }
  const Track& track() const { return track_; }

 private:
  const AccelerationModel& model_;
  const Track& track_;
};

}  // namespace kart
