#pragma once
// Numeric assertions for tests: matrix comparisons that print both sides on failure, and
// the project's standard tolerances in one place.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <sstream>

namespace kart::test {

/// Tolerance for comparing an analytic derivative with central finite differences
/// (error ~ eps^(2/3) times the scale of the third derivative).
inline constexpr double kFiniteDifferenceTolerance = 1e-6;

/// Compares two matrices entry by entry: |a - b| <= tolerance * max(1, |b|) (relative for
/// large entries, absolute for small). On failure prints both matrices, their difference
/// and the worst entry.
template <typename A, typename B>
::testing::AssertionResult compareMatrices(const Eigen::MatrixBase<A>& a,
                                           const Eigen::MatrixBase<B>& b, double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  Eigen::Index worst_row = 0, worst_col = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double error = std::abs(a(i, j) - b(i, j)) / std::max(1.0, std::abs(b(i, j)));
      if (std::isnan(error) || error > worst) {
        worst = std::isnan(error) ? INFINITY : error;
        worst_row = i;
        worst_col = j;
      }
    }
  }
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream message;
  message << "matrices differ by " << worst << " (tolerance " << tolerance << ") at (" << worst_row
          << ", " << worst_col << "): " << a(worst_row, worst_col) << " vs "
          << b(worst_row, worst_col) << "\nfirst:\n"
          << a << "\nsecond:\n"
          << b << "\ndifference:\n"
          << (a - b);
  return ::testing::AssertionFailure() << message.str();
}

/// |actual - expected| <= tolerance * |expected|, printing the relative error on failure.
inline ::testing::AssertionResult relativelyNear(double actual, double expected, double tolerance) {
  const double error = std::abs(actual - expected) / std::abs(expected);
  if (error <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << actual << " vs " << expected << ": relative error " << error << " > " << tolerance;
}

}  // namespace kart::test
