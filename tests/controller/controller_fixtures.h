#pragma once
// Shared by the controller tests: Ipopt settings that never depend on the clock, random LQ
// problems of the OCP's shape for the Riccati and QP solvers, and the paper's OCP on a
// stadium track with a check of every constraint.

#include <Eigen/Core>
#include <random>

#include "controller/ipopt_solver.h"
#include "controller/ocp.h"
#include "controller/riccati.h"
#include "models/nominal_model.h"
#include "tests/tracks/track_fixtures.h"

namespace kart::test {

/// Ipopt with a time cap too long to bind: tests depend on iterations, never on the clock.
inline IpoptSolverSettings untimedIpopt() {
  IpoptSolverSettings settings;
  settings.max_seconds = 600.0;
  return settings;
}

/// Standard normal matrices from one seeded stream.
class GaussianMatrices {
 public:
  explicit GaussianMatrices(unsigned seed) : random_(seed) {}
  Eigen::MatrixXd operator()(int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) m(i, j) = normal_(random_);
    }
    return m;
  }

 private:
  std::mt19937_64 random_;
  std::normal_distribution<double> normal_;
};

/// How random LQ stages are drawn: stage Hessian 0.1 L L' plus `diagonal_shift` on its
/// diagonal and `input_shift` on its input block; gradients `gradient_scale` times
/// normal; A = I + `dynamics_noise` times normal, B = 0.3 normal, b = 0.1 normal.
struct RandomLqShape {
  double input_shift = 0.0;
  double diagonal_shift = 0.0;
  double gradient_scale = 1.0;
  double dynamics_noise = 0.1;
};

/// Fills every stage of `lq` (not the terminal cost) with draws from `draw`.
template <int Nx, int Nu>
void fillRandomStages(RiccatiSolver<Nx, Nu>& lq, GaussianMatrices& draw,
                      const RandomLqShape& shape) {
  for (int k = 0; k < lq.stages(); ++k) {
    LqStage<Nx, Nu>& s = lq.stage(k);
    const Eigen::MatrixXd root = draw(Nx + Nu, Nx + Nu);
    Eigen::MatrixXd h = 0.1 * root * root.transpose();
    h.diagonal().array() += shape.diagonal_shift;
    h.bottomRightCorner(Nu, Nu) += shape.input_shift * Eigen::MatrixXd::Identity(Nu, Nu);
    s.q_xx = h.topLeftCorner(Nx, Nx);
    s.s_ux = h.bottomLeftCorner(Nu, Nx);
    s.r_uu = h.bottomRightCorner(Nu, Nu);
    s.q_x = shape.gradient_scale * draw(Nx, 1);
    s.r_u = shape.gradient_scale * draw(Nu, 1);
    s.a = Eigen::MatrixXd::Identity(Nx, Nx) + shape.dynamics_noise * draw(Nx, Nx);
    s.b = 0.3 * draw(Nx, Nu);
    s.offset = 0.1 * draw(Nx, 1);
  }
}

/// A 120 m straight closed by 12 m half circles.
inline Track stadium() { return Track("stadium", stadiumPoints(120.0, 12.0, 0.5)); }

/// A track, its reference line, the nominal model and the paper's OCP.
struct OcpFixture {
  explicit OcpFixture(Track t = stadium(), const OcpSettings& settings = {})
      : track(std::move(t)),
        reference(ReferenceLine::centreLine(track)),
        model(params),
        dynamics(model, track),
        ocp(settings, dynamics, reference, params),
        data(ocp.createData()) {}
  KartParams params;
  Track track;
  ReferenceLine reference;
  NominalModel model;
  SpatialDynamics dynamics;
  Ocp ocp;
  OcpData data;  ///< unprepared until a test prepares it
};

/// At rest on the centre line but for the speed vx [m/s].
inline StateVector stateAt(double vx) {
  StateVector x = StateVector::Zero();
  x(kVx) = vx;
  return x;
}

/// The largest violation of any constraint of the OCP at a trajectory.
inline double worstViolation(const OcpFixture& f, double s0, const StateVector& x0,
                             const OcpTrajectory& t) {
  double worst = (t.x[0] - x0).lpNorm<Eigen::Infinity>();
  const Box<kStateSize>& sb = f.ocp.stateBounds();
  const Box<kInputSize>& ib = f.ocp.inputBounds();
  for (int j = 0; j <= f.ocp.intervals(); ++j) {
    if (j > 0) {
      worst = std::max(worst, (sb.lower - t.x[j]).maxCoeff());
      worst = std::max(worst, (t.x[j] - sb.upper).maxCoeff());
    }
    const double slack = t.u[std::min(j, f.ocp.intervals() - 1)](kSlack);
    const auto [lower, upper] = f.ocp.trackBounds(s0 + f.ocp.nodeOffset(j));
    worst = std::max({worst, lower - (t.x[j](kEy) + slack), t.x[j](kEy) + slack - upper});
    if (j == f.ocp.intervals()) break;
    worst = std::max(worst, (ib.lower - t.u[j]).maxCoeff());
    worst = std::max(worst, (t.u[j] - ib.upper).maxCoeff());
    const StateVector next = f.ocp.shoot(f.data, s0, j, t.x[j], t.u[j]);
    worst = std::max(worst, (next - t.x[j + 1]).lpNorm<Eigen::Infinity>());
  }
  return worst;
}

}  // namespace kart::test
