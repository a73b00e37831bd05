#pragma once
// Central finite differences, the reference every analytic or automatic derivative of the
// project is checked against (tests use them; nothing in the control loop does).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace kart {

/// Step for central differences of a function of x: eps^(1/3) scaled by |x| (at least 1).
inline double centralDifferenceStep(double x) {
  return std::cbrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, std::abs(x));
}

/// Jacobian of `f: R^n -> R^m` at `x` by central differences. `f` takes a const
/// Eigen::VectorXd& and returns an Eigen::VectorXd.
template <typename Function>
Eigen::MatrixXd centralDifferenceJacobian(const Function& f, const Eigen::VectorXd& x) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd jacobian(f0.size(), x.size());
  Eigen::VectorXd perturbed = x;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = centralDifferenceStep(x[j]);
    perturbed[j] = x[j] + h;
    const Eigen::VectorXd plus = f(perturbed);
    perturbed[j] = x[j] - h;
    const Eigen::VectorXd minus = f(perturbed);
    perturbed[j] = x[j];
    jacobian.col(j) = (plus - minus) / (2.0 * h);
  }
  return jacobian;
}

}  // namespace kart
