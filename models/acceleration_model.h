#pragma once
// The one dynamics interface of the controller: a model of the kart's lateral and yaw
// accelerations. The nominal physics model, the full GP, the SoD GP and the local
// nearest-neighbour GPs implement it; the spatial dynamics wraps any of them.

#include <Eigen/Core>
#include <string>

namespace kart {

/// The model input x_gp = [vx, vy, yaw_rate, acc_cmd, steer, tv]: planar body-frame
/// velocities [m/s], yaw rate [rad/s], commanded acceleration [m/s^2], steering-column angle
/// beta [rad], torque vectoring [m/s^2].
using AccelerationInput = Eigen::Matrix<double, 6, 1>;
/// The model output [dvy/dt [m/s^2], d yaw_rate/dt [rad/s^2]].
using AccelerationOutput = Eigen::Vector2d;
/// d output / d input.
using AccelerationJacobian = Eigen::Matrix<double, 2, 6>;

/// Indices into AccelerationInput.
enum AccelerationInputIndex : int {
  kInputVx = 0,
  kInputVy = 1,
  kInputYawRate = 2,
  kInputAcc = 3,
  kInputSteer = 4,
  kInputTv = 5,
};

/// A model of (dvy/dt, d yaw_rate/dt). Implementations are immutable after construction and
/// safe to evaluate from several threads.
class AccelerationModel {
 public:
  virtual ~AccelerationModel() = default;
  /// The accelerations at `input`; with `jacobian` non-null also their derivatives.
  virtual AccelerationOutput evaluate(const AccelerationInput& input,
                                      AccelerationJacobian* jacobian = nullptr) const = 0;
  /// A short name for logs ("nominal", "gp", ...).
  virtual std::string name() const = 0;
  /// Whether standardDeviation() answers: a learned model's posterior, which a physics
  /// model does not have.
  virtual bool hasUncertainty() const { return false; }
  /// The posterior standard deviations of the two outputs' latent functions (without the
  /// noise) at `input`, in the outputs' units; with `jacobian` non-null also their
  /// derivatives (rows). Zero for a model without uncertainty.
  virtual AccelerationOutput standardDeviation(const AccelerationInput& input,
                                               AccelerationJacobian* jacobian = nullptr) const {
    if (jacobian != nullptr) jacobian->setZero();
    static_cast<void>(input);
    return AccelerationOutput::Zero();
  }
  /// standardDeviation() where only stds above `floor` matter (a bound's check): an output
  /// whose std is at most its floor may be reported as any value in [0, floor], with a zero
  /// Jacobian row; the others exactly. By default every output exactly.
  virtual AccelerationOutput standardDeviationAbove(const AccelerationInput& input,
                                                    const AccelerationOutput& floor,
                                                    AccelerationJacobian* jacobian) const {
    static_cast<void>(floor);
    return standardDeviation(input, jacobian);
  }
};

}  // namespace kart
