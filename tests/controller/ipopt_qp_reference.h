#pragma once
// The independent reference of the structured QP solver: the same QP handed to Ipopt as a
// general sparse NLP (variables node by node, [x_0, u_0, x_1, ..., x_N], x_0 fixed by equal
// bounds; dynamics rows as equalities, general rows as ranges), solved to a tight
// tolerance. Used by the tests only.

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <vector>

#include "common/ipopt_application.h"
#include "controller/structured_qp.h"

namespace kart::test {

/// Ipopt's solution of a structured QP.
template <int Nx, int Nu>
struct IpoptQpSolution {
  bool solved = false;
  std::vector<Eigen::Matrix<double, Nx, 1>> x;
  std::vector<Eigen::Matrix<double, Nu, 1>> u;
};

template <int Nx, int Nu, int Ng>
class IpoptQp final : public Ipopt::TNLP {
 public:
  using Qp = StructuredQpSolver<Nx, Nu, Ng>;
  static constexpr int kNode = Nx + Nu;
  static constexpr int kBlock = kNode * (kNode + 1) / 2;  // one stage's lower triangle

  IpoptQp(Qp& qp, const Eigen::Matrix<double, Nx, 1>& x0, const Eigen::Matrix<double, Nx, 1>& x_lb,
          const Eigen::Matrix<double, Nx, 1>& x_ub, const Eigen::Matrix<double, Nu, 1>& u_lb,
          const Eigen::Matrix<double, Nu, 1>& u_ub)
      : qp_(qp), n_(qp.stages()), x0_(x0), x_lb_(x_lb), x_ub_(x_ub), u_lb_(u_lb), u_ub_(u_ub) {}

  int xi(int k) const { return kNode * k; }
  int ui(int k) const { return kNode * k + Nx; }
  int variables() const { return kNode * n_ + Nx; }
  int rowsOf(int k) const { return k < n_ ? Nx + Ng : Ng; }  // dynamics (k < N), general
  int firstRow(int k) const { return (Nx + Ng) * k; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = variables();
    m = (Nx + Ng) * n_ + Ng;
    nnz_jac = n_ * (Nx * (kNode + 1) + Ng * kNode) + Ng * Nx;
    nnz_h = n_ * kBlock + Nx * (Nx + 1) / 2;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index, double* lo, double* up, Ipopt::Index, double* g_lo,
                       double* g_up) override {
    for (int k = 0; k <= n_; ++k) {
      for (int i = 0; i < Nx; ++i) {
        lo[xi(k) + i] = k == 0 ? x0_(i) : x_lb_(i);
        up[xi(k) + i] = k == 0 ? x0_(i) : x_ub_(i);
      }
      if (k < n_) {
        for (int i = 0; i < Nu; ++i) {
          lo[ui(k) + i] = u_lb_(i);
          up[ui(k) + i] = u_ub_(i);
        }
        for (int i = 0; i < Nx; ++i) g_lo[firstRow(k) + i] = g_up[firstRow(k) + i] = 0.0;
      }
      const int general = firstRow(k) + (k < n_ ? Nx : 0);
      for (int i = 0; i < Ng; ++i) {
        g_lo[general + i] = qp_.constraints(k).lower(i);
        g_up[general + i] = qp_.constraints(k).upper(i);
      }
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, double* z, bool, double*, double*, Ipopt::Index,
                          bool, double*) override {
    std::fill(z, z + n, 0.0);
    for (int i = 0; i < Nx; ++i) z[i] = x0_(i);
    return true;
  }

  bool eval_f(Ipopt::Index, const double* z, bool, double& f) override {
    f = 0.0;
    for (int k = 0; k < n_; ++k) {
      const auto& s = qp_.qp().stage(k);
      const auto x = state(z, k);
      const auto u = input(z, k);
      f += 0.5 * x.dot(s.q_xx * x) + 0.5 * u.dot(s.r_uu * u) + u.dot(s.s_ux * x) + s.q_x.dot(x) +
           s.r_u.dot(u);
    }
    const auto x = state(z, n_);
    f += 0.5 * x.dot(qp_.qp().terminalHessian() * x) + qp_.qp().terminalGradient().dot(x);
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const double* z, bool, double* grad) override {
    std::fill(grad, grad + n, 0.0);
    for (int k = 0; k < n_; ++k) {
      const auto& s = qp_.qp().stage(k);
      const auto x = state(z, k);
      const auto u = input(z, k);
      Eigen::Map<Eigen::Matrix<double, Nx, 1>>(grad + xi(k)) =
          s.q_xx * x + s.s_ux.transpose() * u + s.q_x;
      Eigen::Map<Eigen::Matrix<double, Nu, 1>>(grad + ui(k)) = s.r_uu * u + s.s_ux * x + s.r_u;
    }
    Eigen::Map<Eigen::Matrix<double, Nx, 1>>(grad + xi(n_)) =
        qp_.qp().terminalHessian() * state(z, n_) + qp_.qp().terminalGradient();
    return true;
  }

  bool eval_g(Ipopt::Index, const double* z, bool, Ipopt::Index, double* g) override {
    for (int k = 0; k <= n_; ++k) {
      const auto x = state(z, k);
      const auto& c = qp_.constraints(k);
      if (k < n_) {
        const auto& s = qp_.qp().stage(k);
        const auto u = input(z, k);
        Eigen::Map<Eigen::Matrix<double, Nx, 1>>(g + firstRow(k)) =
            s.a * x + s.b * u + s.offset - state(z, k + 1);
        Eigen::Map<Eigen::Matrix<double, Ng, 1>>(g + firstRow(k) + Nx) = c.c * x + c.d * u;
      } else {
        Eigen::Map<Eigen::Matrix<double, Ng, 1>>(g + firstRow(k)) = c.c * x;
      }
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const double*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* r,
                  Ipopt::Index* c, double* v) override {
    int e = 0;
    auto put = [&](int row, int col, double value) {
      if (v == nullptr) {
        r[e] = row;
        c[e] = col;
      } else {
        v[e] = value;
      }
      ++e;
    };
    for (int k = 0; k <= n_; ++k) {
      const auto& g = qp_.constraints(k);
      if (k < n_) {
        const auto& s = qp_.qp().stage(k);
        for (int i = 0; i < Nx; ++i) {
          for (int j = 0; j < Nx; ++j) put(firstRow(k) + i, xi(k) + j, s.a(i, j));
          for (int j = 0; j < Nu; ++j) put(firstRow(k) + i, ui(k) + j, s.b(i, j));
          put(firstRow(k) + i, xi(k + 1) + i, -1.0);
        }
        for (int i = 0; i < Ng; ++i) {
          for (int j = 0; j < Nx; ++j) put(firstRow(k) + Nx + i, xi(k) + j, g.c(i, j));
          for (int j = 0; j < Nu; ++j) put(firstRow(k) + Nx + i, ui(k) + j, g.d(i, j));
        }
      } else {
        for (int i = 0; i < Ng; ++i) {
          for (int j = 0; j < Nx; ++j) put(firstRow(k) + i, xi(k) + j, g.c(i, j));
        }
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const double*, bool, double sigma, Ipopt::Index, const double*, bool,
              Ipopt::Index, Ipopt::Index* r, Ipopt::Index* c, double* v) override {
    int e = 0;
    for (int k = 0; k <= n_; ++k) {
      Eigen::Matrix<double, kNode, kNode> h = Eigen::Matrix<double, kNode, kNode>::Zero();
      if (k < n_) {
        const auto& s = qp_.qp().stage(k);
        h.template topLeftCorner<Nx, Nx>() = s.q_xx;
        h.template bottomRightCorner<Nu, Nu>() = s.r_uu;
        h.template bottomLeftCorner<Nu, Nx>() = s.s_ux;
      } else {
        h.template topLeftCorner<Nx, Nx>() = qp_.qp().terminalHessian();
      }
      const int size = k < n_ ? kNode : Nx;
      for (int i = 0; i < size; ++i) {
        for (int j = 0; j <= i; ++j) {
          if (v == nullptr) {
            r[e] = xi(k) + i;
            c[e] = xi(k) + j;
          } else {
            v[e] = sigma * h(i, j);
          }
          ++e;
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const double* z, const double*,
                         const double*, Ipopt::Index, const double*, const double*, double,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_.solved = status == Ipopt::SUCCESS;
    for (int k = 0; k <= n_; ++k) {
      solution_.x.push_back(state(z, k));
      if (k < n_) solution_.u.push_back(input(z, k));
    }
  }

  const IpoptQpSolution<Nx, Nu>& solution() const { return solution_; }

 private:
  Eigen::Matrix<double, Nx, 1> state(const double* z, int k) const {
    return Eigen::Map<const Eigen::Matrix<double, Nx, 1>>(z + xi(k));
  }
  Eigen::Matrix<double, Nu, 1> input(const double* z, int k) const {
    return Eigen::Map<const Eigen::Matrix<double, Nu, 1>>(z + ui(k));
  }

  Qp& qp_;
  int n_;
  Eigen::Matrix<double, Nx, 1> x0_, x_lb_, x_ub_;
  Eigen::Matrix<double, Nu, 1> u_lb_, u_ub_;
  IpoptQpSolution<Nx, Nu> solution_;
};

/// Solves the QP held by `qp` (its terms, its general rows, the given box bounds) from
/// x_0 = x0 with Ipopt to tol 1e-12.
template <int Nx, int Nu, int Ng>
IpoptQpSolution<Nx, Nu> solveWithIpopt(StructuredQpSolver<Nx, Nu, Ng>& qp,
                                       const Eigen::Matrix<double, Nx, 1>& x0,
                                       const Eigen::Matrix<double, Nx, 1>& x_lb,
                                       const Eigen::Matrix<double, Nx, 1>& x_ub,
                                       const Eigen::Matrix<double, Nu, 1>& u_lb,
                                       const Eigen::Matrix<double, Nu, 1>& u_ub) {
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeIpoptApplication();
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-12);
  app->Options()->SetIntegerValue("max_iter", 500);
  app->Options()->SetNumericValue("bound_relax_factor",
                                  0.0);  // its default moves bounds by 1e-8|b|
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("jac_d_constant", "yes");
  auto* nlp = new IpoptQp<Nx, Nu, Ng>(qp, x0, x_lb, x_ub, u_lb, u_ub);
  const Ipopt::SmartPtr<Ipopt::TNLP> owner(nlp);
  app->OptimizeTNLP(owner);
  return nlp->solution();
}

}  // namespace kart::test
