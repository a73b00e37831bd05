#pragma once
// Shared by the controller tests: Ipopt settings that never depend on the clock, and random
// LQ problems of the OCP's shape for the Riccati and QP solvers.

#include <Eigen/Core>
#include <random>

#include "controller/ipopt_solver.h"
#include "controller/riccati.h"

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

}  // namespace kart::test
