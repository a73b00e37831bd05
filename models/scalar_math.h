#pragma once
// Math that works on double and on Eigen::AutoDiffScalar alike (Eigen 3.4's AutoDiff has no
// atan, and its atan2 allocates a dynamic temporary: the chain rule by hand instead).

#include <cmath>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>

namespace kart {

/// atan(x) for double or AutoDiffScalar.
template <class Scalar>
Scalar arcTangent(const Scalar& x) {
  if constexpr (std::is_same_v<Scalar, double>) {
    return std::atan(x);
  } else {
    const double v = x.value();
    return Scalar(std::atan(v), x.derivatives() / (1.0 + v * v));
  }
}

}  // namespace kart
