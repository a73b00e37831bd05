#pragma once
// Math that works on double and on Eigen::AutoDiffScalar alike (Eigen 3.4's AutoDiff has no
// atan: it goes through atan2).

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
    using std::atan2;
    return atan2(x, Scalar(1.0));
  }
}

}  // namespace kart
