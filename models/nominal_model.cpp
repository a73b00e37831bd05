#include "models/nominal_model.h"

#include <cmath>
#include <stdexcept>

#include "common/gravity.h"
#include "models/scalar_math.h"

namespace kart {
namespace {

/// The friction ellipse's factor never falls below sqrt of this (a saturated wheel keeps a
/// little side force, and the model stays differentiable).
constexpr double kMinEllipse = 0.01;

template <class Scalar>
Scalar magicFormula(const PacejkaParams& p, const Scalar& slip) {
  using std::sin;
  const Scalar bx = p.b * slip;
  const Scalar argument = p.e == 0.0 ? bx : Scalar(bx - p.e * (bx - arcTangent(bx)));
  return Scalar(p.d * sin(Scalar(p.c * arcTangent(argument))));
}

}  // namespace

NominalModel::NominalModel(const KartParams& params) : params_(params) {
  validateKartParams(params_, "nominal model parameters");
}

void NominalModel::setRearGripShare(double share) {
  if (!(share > 0.0 && share <= 1.0)) {
    throw std::invalid_argument("nominal model: a rear grip share outside (0, 1]");
  }
  rear_grip_share_ = share;
}

template <class Scalar>
void NominalModel::lateralForces(const Scalar* x, Scalar& front_lateral, Scalar& rear_left,
                                 Scalar& rear_right) const {
  using std::cos;
  using std::sqrt;
  const ChassisParams& c = params_.chassis;
  const Scalar& vx = x[kInputVx];
  const Scalar& vy = x[kInputVy];
  const Scalar& r = x[kInputYawRate];
  const Scalar& acc = x[kInputAcc];
  const Scalar& beta = x[kInputSteer];
  const Scalar& tv = x[kInputTv];
  const double m = c.mass_kg, lf = c.cog_to_front_m, lr = c.cog_to_rear_m;
  const double wr = c.half_track_rear_m, h = c.cog_height_m, wheelbase = lf + lr;

  const Scalar delta =
      params_.steering.map_linear * beta + params_.steering.map_cubic * beta * beta * beta;
  // Slip angles of the three wheels (positive slip: force to the left).
  const Scalar alpha_front = delta - arcTangent(Scalar((vy + lf * r) / vx));
  const Scalar alpha_left = -arcTangent(Scalar((vy - lr * r) / (vx - wr * r)));
  const Scalar alpha_right = -arcTangent(Scalar((vy - lr * r) / (vx + wr * r)));

  // Normal loads with longitudinal load transfer, per wheel.
  const Scalar load_front = m * (kGravity * lr - h * acc) / wheelbase;
  const Scalar load_rear_wheel = 0.5 * m * (kGravity * lf + h * acc) / wheelbase;

  const Scalar force_front = load_front / kGravity * magicFormula(params_.tyre_front, alpha_front);
  // The driven rear wheels: their longitudinal force takes its share of the friction ellipse.
  const double rear_share = acc < 0.0 ? 1.0 - params_.drive.brake_front_share : 1.0;
  const double rear_peak = rear_grip_share_ * params_.tyre_rear.d;
  const Scalar friction_rear = load_rear_wheel * (rear_peak / kGravity);
  auto ellipse = [&](const Scalar& longitudinal) -> Scalar {  // not auto: sqrt is lazy
    const Scalar ratio = longitudinal / friction_rear;
    Scalar remaining = 1.0 - ratio * ratio;
    if (remaining < kMinEllipse) remaining = Scalar(kMinEllipse) + 0.0 * remaining;
    return Scalar(sqrt(remaining));
  };
  const Scalar longitudinal_left = 0.5 * m * (rear_share * acc - 0.5 * tv);
  const Scalar longitudinal_right = 0.5 * m * (rear_share * acc + 0.5 * tv);
  const Scalar force_left = rear_grip_share_ * load_rear_wheel / kGravity *
                            magicFormula(params_.tyre_rear, alpha_left) *
                            ellipse(longitudinal_left);
  const Scalar force_right = rear_grip_share_ * load_rear_wheel / kGravity *
                             magicFormula(params_.tyre_rear, alpha_right) *
                             ellipse(longitudinal_right);

  front_lateral = force_front * cos(delta);
  rear_left = force_left;
  rear_right = force_right;
}

template <class Scalar>
void NominalModel::accelerations(const Scalar* x, Scalar* out) const {
  const ChassisParams& c = params_.chassis;
  const double m = c.mass_kg;
  Scalar front_lateral, left, right;
  lateralForces(x, front_lateral, left, right);
  const Scalar yaw_moment = c.half_track_rear_m * 0.5 * m * x[kInputTv];
  out[0] = (front_lateral + left + right) / m - x[kInputVx] * x[kInputYawRate];
  out[1] = (c.cog_to_front_m * front_lateral - c.cog_to_rear_m * (left + right) + yaw_moment) /
           c.yaw_inertia_kgm2;
}

double NominalModel::rearLateralAcceleration(const AccelerationInput& input) const {
  double front_lateral = 0.0, left = 0.0, right = 0.0;
  lateralForces(input.data(), front_lateral, left, right);
  return (left + right) / params_.chassis.mass_kg;
}

AccelerationOutput NominalModel::evaluate(const AccelerationInput& input,
                                          AccelerationJacobian* jacobian) const {
  AccelerationOutput output;
  if (jacobian == nullptr) {
    accelerations(input.data(), output.data());
    return output;
  }
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 6, 1>>;
  Dual x[6];
  for (int i = 0; i < 6; ++i) x[i] = Dual(input(i), 6, i);
  Dual y[2];
  accelerations(x, y);
  for (int k = 0; k < 2; ++k) {
    output(k) = y[k].value();
    jacobian->row(k) = y[k].derivatives().transpose();
  }
  return output;
}

template void NominalModel::accelerations<double>(const double*, double*) const;

}  // namespace kart
