#pragma once
// The minimum-curvature reference line (the NMPC's terminal reference, as in the paper):
// lateral offsets n_i from the centre line, within the track edges less a margin, that
// minimise the summed squared curvature of the line through the points C_i + n_i N_i.
//
// Curvature is nonlinear in n, so the problem is solved by Gauss-Newton: each iteration
// linearises the discrete curvatures around the current offsets and solves the resulting
// bound-constrained least-squares QP with Ipopt, then takes the longest step (1, 1/2, ...)
// that lowers the true cost. The idea follows Heilmeier et al., "Minimum curvature
// trajectory planning and control for an autonomous race car", Vehicle System Dynamics 2019.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "common/range.h"
#include "tracks/reference_line.h"

namespace kart {

/// Settings of the minimum-curvature optimisation.
struct MinCurvatureSettings {
  double step_m = 1.0;        ///< spacing of the optimised offsets along the centre line [m]
  double margin_m = 1.0;      ///< distance kept from either track edge [m]
  int max_iterations = 40;    ///< Gauss-Newton iterations at most
  double tolerance_m = 1e-4;  ///< stop once no offset moves more than this [m]

  /// Lists the fields for reading and writing configs (common/config.h).
  template <class Visitor>
  void visit(Visitor& v) {
    v("step_m", step_m, "spacing of the optimised offsets along the centre line [m]",
      Range{0.2, 50});
    v("margin_m", margin_m, "distance kept from either track edge [m]", Range{0, 50});
    v("max_iterations", max_iterations, "Gauss-Newton iterations at most", Range{1, 200});
    v("tolerance_m", tolerance_m, "stop once no offset moves more than this [m]",
      Range::above(0, 1));
  }
};

/// The outcome of the optimisation.
struct MinCurvatureResult {
  ReferenceLine line;         ///< the optimised line
  std::vector<double> lower;  ///< lower offset bound at each sample [m]
  std::vector<double> upper;  ///< upper offset bound at each sample [m]
  int iterations = 0;         ///< Gauss-Newton iterations done
  bool converged = false;     ///< tolerance reached within max_iterations
  double centre_cost = 0.0;   ///< sum of squared discrete curvatures of the centre line
  double cost = 0.0;          ///< the same for the optimised line
  double seconds = 0.0;       ///< wall time
};

/// Discrete curvatures of the closed path P_i = C_i + n_i N_i (central differences, the
/// parametrisation-free formula (x'y'' - y'x'') / |P'|^3) and their Jacobian with respect to
/// the offsets n (cyclic tridiagonal). `centre` and `normals` (unit, pointing left) per sample.
struct OffsetCurvature {
  Eigen::VectorXd kappa;                 ///< [1/m]
  Eigen::SparseMatrix<double> jacobian;  ///< d kappa / d n [1/m^2]
};
OffsetCurvature offsetPathCurvature(const std::vector<Point2>& centre,
                                    const std::vector<Point2>& normals,
                                    const Eigen::VectorXd& offsets);

/// The most points a minimum-curvature line has (track length over step_m): a 20 km track at
/// 0.2 m. What it costs is measured in docs/reliability.md.
inline constexpr double kMaxRacelinePoints = 100000;

/// Computes the minimum-curvature line of `track`. Where the track is narrower than twice
/// the margin, the offset is pinned to the middle of what is there. Throws InputError for
/// settings outside their ranges or more than kMaxRacelinePoints points, and
/// std::runtime_error if Ipopt fails to solve a subproblem.
MinCurvatureResult computeMinCurvatureLine(const Track& track,
                                           const MinCurvatureSettings& settings = {});

}  // namespace kart
