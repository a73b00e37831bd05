#pragma once
// The Riccati recursion for linear-quadratic OCPs: the kernel of the structured QP solver
// Every Newton step of an interior-point method on an OCP-structured QP is an
// equality-constrained LQ problem (the barrier adds diagonal terms to Q and R), and the
// recursion solves it in O(N (nx + nu)^3) with fixed-size matrices and memory sized once:
//
//   min  sum_k 1/2 [x_k; u_k]' [Q_k S_k'; S_k R_k] [x_k; u_k] + q_k' x_k + r_k' u_k
//        + 1/2 x_N' Q_N x_N + q_N' x_N
//   s.t. x_{k+1} = A_k x_k + B_k u_k + b_k  (k = 0..N-1),  x_0 given.

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace kart {

/// The Cholesky factor L (A = L L') of a small symmetric positive definite matrix of a size
/// known at compile time, and solves with it in loops the compiler unrolls, where Eigen's LLT
/// sends a matrix right-hand side (the Riccati recursion's 4 x 9 feedback solve) through its
/// blocked, packing triangular solver (docs/benchmarks.md).
template <int N>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;

  /// Factorises the lower triangle of `a`; false (and the factor unspecified) unless `a` is
  /// positive definite (a pivot not positive, or not finite).
  bool compute(const Matrix& a) {
    for (int j = 0; j < N; ++j) {
      double pivot = a(j, j);
      for (int k = 0; k < j; ++k) pivot -= l_(j, k) * l_(j, k);
      if (!(pivot > 0.0) || !std::isfinite(pivot)) return false;
      l_(j, j) = std::sqrt(pivot);
      inverse_diagonal_(j) = 1.0 / l_(j, j);
      for (int i = j + 1; i < N; ++i) {
        double v = a(i, j);
        for (int k = 0; k < j; ++k) v -= l_(i, k) * l_(j, k);
        l_(i, j) = v * inverse_diagonal_(j);
      }
    }
    return true;
  }

  /// b := A^-1 b for every column of b (N rows), after compute() succeeded.
  template <class Rhs>
  void solveInPlace(Eigen::MatrixBase<Rhs>& b) const {
    for (Eigen::Index c = 0; c < b.cols(); ++c) {
      for (int i = 0; i < N; ++i) {  // L y = b
        double v = b(i, c);
        for (int k = 0; k < i; ++k) v -= l_(i, k) * b(k, c);
        b(i, c) = v * inverse_diagonal_(i);
      }
      for (int i = N - 1; i >= 0; --i) {  // L' x = y
        double v = b(i, c);
        for (int k = i + 1; k < N; ++k) v -= l_(k, i) * b(k, c);
        b(i, c) = v * inverse_diagonal_(i);
      }
    }
  }

 private:
  Matrix l_ = Matrix::Identity();
  Eigen::Matrix<double, N, 1> inverse_diagonal_ = Eigen::Matrix<double, N, 1>::Ones();
};

/// out = a b (plus `out` if `accumulate`) for small fixed-size matrices, column by column as
/// sums of a's columns: every operation a whole column (packets down it). Eigen's lazy
/// product of two 9 x 9 matrices costs 2.5 times the instructions: its coefficient-wise
/// evaluation re-aligns every column of an odd row count (callgrind).
template <int R, int K, int C>
void multiplyInto(const Eigen::Matrix<double, R, K>& a, const Eigen::Matrix<double, K, C>& b,
                  Eigen::Matrix<double, R, C>& out, bool accumulate = false) {
  for (int j = 0; j < C; ++j) {
    Eigen::Matrix<double, R, 1> column = accumulate ? out.col(j).eval() : a.col(0) * b(0, j);
    for (int k = accumulate ? 0 : 1; k < K; ++k) column += a.col(k) * b(k, j);
    out.col(j) = column;
  }
}

/// One stage of an LQ problem with nx states and nu inputs (the comment above: Q, R, S,
/// q, r, A, B, b).
template <int Nx, int Nu>
struct LqStage {
  Eigen::Matrix<double, Nx, Nx> q_xx = Eigen::Matrix<double, Nx, Nx>::Zero();  ///< Q
  Eigen::Matrix<double, Nu, Nu> r_uu = Eigen::Matrix<double, Nu, Nu>::Zero();  ///< R
  Eigen::Matrix<double, Nu, Nx> s_ux = Eigen::Matrix<double, Nu, Nx>::Zero();  ///< S
  Eigen::Matrix<double, Nx, 1> q_x = Eigen::Matrix<double, Nx, 1>::Zero();     ///< q
  Eigen::Matrix<double, Nu, 1> r_u = Eigen::Matrix<double, Nu, 1>::Zero();     ///< r
  Eigen::Matrix<double, Nx, Nx> a = Eigen::Matrix<double, Nx, Nx>::Zero();     ///< A
  Eigen::Matrix<double, Nx, Nu> b = Eigen::Matrix<double, Nx, Nu>::Zero();     ///< B
  Eigen::Matrix<double, Nx, 1> offset = Eigen::Matrix<double, Nx, 1>::Zero();  ///< b
};

/// An LQ problem over N stages, its solution and the recursion's workspace, all sized at
/// construction: solve() allocates nothing.
template <int Nx, int Nu>
class RiccatiSolver {
 public:
  using StateVector = Eigen::Matrix<double, Nx, 1>;
  using InputVector = Eigen::Matrix<double, Nu, 1>;
  using StateMatrix = Eigen::Matrix<double, Nx, Nx>;

  /// A problem of `stages` stages (N >= 1), all terms zero.
  explicit RiccatiSolver(int stages)
      : stages_(checked(stages)),
        terminal_hessian_(StateMatrix::Zero()),
        terminal_gradient_(StateVector::Zero()),
        value_hessian_(stages + 1),
        value_gradient_(stages + 1),
        feedback_(stages),
        feedforward_(stages),
        transposed_a_(stages, StateMatrix::Zero()),
        transposed_b_(stages, Eigen::Matrix<double, Nu, Nx>::Zero()),
        transposed_feedback_(stages, Eigen::Matrix<double, Nx, Nu>::Zero()),
        x_(stages + 1),
        u_(stages),
        lambda_(stages + 1),
        llts_(stages) {}

  int stages() const { return static_cast<int>(stages_.size()); }
  /// Stage k's terms (k = 0..N-1), to be filled before solve().
  LqStage<Nx, Nu>& stage(int k) { return stages_[static_cast<std::size_t>(k)]; }
  const LqStage<Nx, Nu>& stage(int k) const { return stages_[static_cast<std::size_t>(k)]; }
  /// The terminal cost 1/2 x_N' Q_N x_N + q_N' x_N: Q_N and q_N.
  StateMatrix& terminalHessian() { return terminal_hessian_; }
  const StateMatrix& terminalHessian() const { return terminal_hessian_; }
  StateVector& terminalGradient() { return terminal_gradient_; }
  const StateVector& terminalGradient() const { return terminal_gradient_; }

  /// Solves from x_0 = x0. Returns false (and leaves the solution unspecified) if a
  /// reduced input Hessian R_k + B_k' P_{k+1} B_k is not positive definite, i.e. the
  /// problem is not strictly convex in the inputs.
  bool solve(const StateVector& x0) {
    if (!factorise()) return false;
    solveFactorised(x0);
    return true;
  }

  /// The matrix part of the recursion: P_k, K_k and the factors of the reduced input
  /// Hessians, from Q, R, S, A, B and Q_N (not the gradients, offsets or x0). False if a
  /// reduced input Hessian is not positive definite.
  bool factorise() {
    const int n = stages();
    value_hessian_[n] = terminal_hessian_;
    for (int k = n - 1; k >= 0; --k) {
      const LqStage<Nx, Nu>& s = stages_[k];
      const StateMatrix& p_next = value_hessian_[k + 1];
      // Fixed-size column products (multiplyInto); a transposed factor is transposed
      // first, so that every product runs down columns.
      Eigen::Matrix<double, Nx, Nx> pa;
      Eigen::Matrix<double, Nx, Nu> pb;
      multiplyInto(p_next, s.a, pa);
      multiplyInto(p_next, s.b, pb);
      const Eigen::Matrix<double, Nu, Nx>& b_t = transposed_b_[k] = s.b.transpose();
      Eigen::Matrix<double, Nu, Nu> r_bar = s.r_uu;
      Eigen::Matrix<double, Nu, Nx> s_bar = s.s_ux;
      multiplyInto(b_t, pb, r_bar, true);
      multiplyInto(b_t, pa, s_bar, true);
      SmallCholesky<Nu>& llt = llts_[k];
      if (!llt.compute(r_bar)) return false;
      feedback_[k] = -s_bar;
      llt.solveInPlace(feedback_[k]);
      StateMatrix& p = value_hessian_[k];
      p = s.q_xx;
      const StateMatrix& a_t = transposed_a_[k] = s.a.transpose();
      const Eigen::Matrix<double, Nx, Nu> s_bar_t = s_bar.transpose();
      multiplyInto(a_t, pa, p, true);
      multiplyInto(s_bar_t, feedback_[k], p, true);
      transposed_feedback_[k] = feedback_[k].transpose();
      p = 0.5 * (p + p.transpose()).eval();  // keep it symmetric
    }
    return true;
  }

  /// The vector part, after factorise() of the same matrices: any gradients, offsets and
  /// x0 (what changes between an interior-point method's predictor and corrector).
  void solveFactorised(const StateVector& x0) {
    const int n = stages();
    value_gradient_[n] = terminal_gradient_;
    for (int k = n - 1; k >= 0; --k) {
      const LqStage<Nx, Nu>& s = stages_[k];
      // Products down columns only (multiplyInto), with the transposes factorise() kept.
      StateVector carried = value_gradient_[k + 1];
      multiplyInto(value_hessian_[k + 1], s.offset, carried, true);
      InputVector r_u_bar = s.r_u;
      multiplyInto(transposed_b_[k], carried, r_u_bar, true);
      feedforward_[k] = -r_u_bar;
      llts_[k].solveInPlace(feedforward_[k]);
      // S_bar' k = K' r_bar, since K = -R_bar^-1 S_bar and k = -R_bar^-1 r_bar.
      StateVector& gradient = value_gradient_[k];
      gradient = s.q_x;
      multiplyInto(transposed_a_[k], carried, gradient, true);
      multiplyInto(transposed_feedback_[k], r_u_bar, gradient, true);
    }
    x_[0] = x0;
    for (int k = 0; k < n; ++k) {
      const LqStage<Nx, Nu>& s = stages_[k];
      u_[k] = feedforward_[k];
      multiplyInto(feedback_[k], x_[k], u_[k], true);
      x_[k + 1] = s.offset;
      multiplyInto(s.a, x_[k], x_[k + 1], true);
      multiplyInto(s.b, u_[k], x_[k + 1], true);
    }
    for (int k = 0; k <= n; ++k) {
      lambda_[k] = value_gradient_[k];
      multiplyInto(value_hessian_[k], x_[k], lambda_[k], true);
    }
  }

  /// The solution: states x_0..x_N, inputs u_0..u_{N-1}.
  const StateVector& x(int k) const { return x_[static_cast<std::size_t>(k)]; }
  const InputVector& u(int k) const { return u_[static_cast<std::size_t>(k)]; }
  /// The multiplier of the dynamics constraint that defines x_k (k >= 1), i.e. the
  /// derivative of the optimal cost-to-go at x_k; lambda(0) is that of x_0 = x0.
  const StateVector& lambda(int k) const { return lambda_[static_cast<std::size_t>(k)]; }

 private:
  static int checked(int stages) {
    if (stages < 1) throw std::invalid_argument("Riccati solver: need at least one stage");
    return stages;
  }

  std::vector<LqStage<Nx, Nu>> stages_;
  StateMatrix terminal_hessian_;
  StateVector terminal_gradient_;
  std::vector<StateMatrix> value_hessian_;                   ///< P_k: the cost-to-go's Hessian
  std::vector<StateVector> value_gradient_;                  ///< p_k: its gradient at x = 0
  std::vector<Eigen::Matrix<double, Nu, Nx>> feedback_;      ///< K_k: u_k = K_k x_k + k_k
  std::vector<InputVector> feedforward_;                     ///< k_k
  std::vector<StateMatrix> transposed_a_;                    ///< A_k', kept by factorise()
  std::vector<Eigen::Matrix<double, Nu, Nx>> transposed_b_;  ///< B_k'
  std::vector<Eigen::Matrix<double, Nx, Nu>> transposed_feedback_;  ///< K_k'
  std::vector<StateVector> x_;
  std::vector<InputVector> u_;
  std::vector<StateVector> lambda_;
  std::vector<SmallCholesky<Nu>> llts_;  ///< of R_k + B_k' P_k+1 B_k
};

}  // namespace kart
