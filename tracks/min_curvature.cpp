#include "tracks/min_curvature.h"

#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "common/config.h"
#include "common/input_error.h"
#include "common/ipopt_application.h"

namespace kart {
namespace {

// The Gauss-Newton subproblem as an Ipopt NLP with bounds only:
//   min_n 1/2 |kappa0 + J (n - n0)|^2 + 1/2 mu |n - n0|^2,  lower <= n <= upper.
// Its Hessian J^T J + mu I is constant and banded (cyclic, half-bandwidth 2).
class GaussNewtonQp : public Ipopt::TNLP {
 public:
  GaussNewtonQp(const Eigen::VectorXd& kappa0, const Eigen::SparseMatrix<double>& jacobian,
                const Eigen::VectorXd& n0, const std::vector<double>& lower,
                const std::vector<double>& upper, double mu)
      : kappa0_(kappa0), jacobian_(jacobian), n0_(n0), lower_(lower), upper_(upper), mu_(mu) {
    Eigen::SparseMatrix<double> identity(n0.size(), n0.size());
    identity.setIdentity();
    hessian_ = Eigen::SparseMatrix<double>(jacobian.transpose() * jacobian + mu * identity)
                   .triangularView<Eigen::Lower>();
    hessian_.makeCompressed();
    solution_ = n0;
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Ipopt::Index>(n0_.size());
    m = 0;
    nnz_jac_g = 0;
    nnz_h_lag = static_cast<Ipopt::Index>(hessian_.nonZeros());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                       Ipopt::Number*, Ipopt::Number*) override {
    for (Ipopt::Index i = 0; i < n; ++i) {
      x_l[i] = lower_[static_cast<std::size_t>(i)];
      x_u[i] = upper_[static_cast<std::size_t>(i)];
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    for (Ipopt::Index i = 0; i < n; ++i) x[i] = n0_[i];
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& value) override {
    const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(x, n) - n0_;
    value = 0.5 * (kappa0_ + jacobian_ * d).squaredNorm() + 0.5 * mu_ * d.squaredNorm();
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(x, n) - n0_;
    Eigen::Map<Eigen::VectorXd>(grad, n) =
        jacobian_.transpose() * (kappa0_ + jacobian_ * d) + mu_ * d;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override {
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index*, Ipopt::Index*, Ipopt::Number*) override {
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
              Ipopt::Number* values) override {
    Ipopt::Index k = 0;
    for (int col = 0; col < hessian_.outerSize(); ++col) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(hessian_, col); it; ++it, ++k) {
        if (values == nullptr) {
          rows[k] = static_cast<Ipopt::Index>(it.row());
          cols[k] = static_cast<Ipopt::Index>(it.col());
        } else {
          values[k] = obj_factor * it.value();
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  const Eigen::VectorXd& solution() const { return solution_; }

 private:
  const Eigen::VectorXd& kappa0_;
  const Eigen::SparseMatrix<double>& jacobian_;
  const Eigen::VectorXd& n0_;
  const std::vector<double>& lower_;
  const std::vector<double>& upper_;
  double mu_;
  Eigen::SparseMatrix<double> hessian_;
  Eigen::VectorXd solution_;
};

double cost(const Eigen::VectorXd& kappa) { return kappa.squaredNorm(); }

}  // namespace

OffsetCurvature offsetPathCurvature(const std::vector<Point2>& centre,
                                    const std::vector<Point2>& normals,
                                    const Eigen::VectorXd& offsets) {
  const auto n = static_cast<Eigen::Index>(centre.size());
  auto point = [&](Eigen::Index i) {
    const auto k = static_cast<std::size_t>((i + n) % n);
    return Point2{centre[k].x + offsets[(i + n) % n] * normals[k].x,
                  centre[k].y + offsets[(i + n) % n] * normals[k].y};
  };
  OffsetCurvature out;
  out.kappa.resize(n);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(3 * static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point2 prev = point(i - 1);
    const Point2 here = point(i);
    const Point2 next = point(i + 1);
    // Derivatives with respect to the sample index (the formula is parametrisation-free).
    const double a = 0.5 * (next.x - prev.x);         // x'
    const double b = 0.5 * (next.y - prev.y);         // y'
    const double c = next.x - 2.0 * here.x + prev.x;  // x''
    const double d = next.y - 2.0 * here.y + prev.y;  // y''
    const double speed_squared = a * a + b * b;
    const double denominator = speed_squared * std::sqrt(speed_squared);
    const double kappa = (a * d - b * c) / denominator;
    out.kappa[i] = kappa;
    // Partial derivatives of kappa with respect to a, b, c, d.
    const double ka = d / denominator - 3.0 * kappa * a / speed_squared;
    const double kb = -c / denominator - 3.0 * kappa * b / speed_squared;
    const double kc = -b / denominator;
    const double kd = a / denominator;
    // d(a,b,c,d)/d(point j) for j = i-1, i, i+1: a = (x+ - x-)/2, c = x+ - 2x + x-.
    const double weight_a[3] = {-0.5, 0.0, 0.5};
    const double weight_c[3] = {1.0, -2.0, 1.0};
    for (int j = 0; j < 3; ++j) {
      const Eigen::Index column = (i - 1 + j + n) % n;
      const Point2& normal = normals[static_cast<std::size_t>(column)];
      const double dx = ka * weight_a[j] + kc * weight_c[j];
      const double dy = kb * weight_a[j] + kd * weight_c[j];
      entries.emplace_back(i, column, dx * normal.x + dy * normal.y);
    }
  }
  out.jacobian.resize(n, n);
  out.jacobian.setFromTriplets(entries.begin(), entries.end());
  return out;
}

MinCurvatureResult computeMinCurvatureLine(const Track& track,
                                           const MinCurvatureSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  checkRanges(settings, "raceline settings");
  const double points = track.length() / settings.step_m;
  if (!(points <= kMaxRacelinePoints)) {
    throw InputError("raceline settings", 0, "step_m",
                     Range::number(settings.step_m) + " m on a " +
                         Range::number(std::round(track.length())) + " m track makes more than " +
                         Range::number(kMaxRacelinePoints) + " points");
  }
  const int count = std::max(8, static_cast<int>(std::lround(points)));
  const auto size = static_cast<std::size_t>(count);
  std::vector<double> s(size), lower(size), upper(size);
  std::vector<Point2> centre(size), normals(size);
  for (std::size_t i = 0; i < size; ++i) {
    s[i] = track.length() * static_cast<double>(i) / count;
    const CurveSample c = track.evaluate(s[i]);
    centre[i] = {c.x, c.y};
    normals[i] = {-std::sin(c.heading), std::cos(c.heading)};
    lower[i] = -track.widthRight(s[i]) + settings.margin_m;
    upper[i] = track.widthLeft(s[i]) - settings.margin_m;
    if (lower[i] > upper[i]) lower[i] = upper[i] = 0.5 * (lower[i] + upper[i]);
  }

  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(count);
  OffsetCurvature current = offsetPathCurvature(centre, normals, offsets);
  MinCurvatureResult result{ReferenceLine::centreLine(track), lower, upper};
  result.centre_cost = cost(current.kappa);
  double current_cost = result.centre_cost;

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = makeIpoptApplication();
  if (Ipopt::IsNull(app)) throw std::runtime_error("min-curvature line: Ipopt did not initialise");
  app->Options()->SetStringValue("hessian_constant", "yes");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetIntegerValue("max_iter", 500);

  for (int iteration = 1; iteration <= settings.max_iterations; ++iteration) {
    result.iterations = iteration;
    // A little Levenberg-Marquardt damping: rigid motions of the path leave its curvature
    // unchanged, so J^T J alone is singular where the bounds are inactive.
    const double mu = 1e-8 * (current.jacobian.cwiseAbs2().sum() / count);
    Ipopt::SmartPtr<GaussNewtonQp> qp =
        new GaussNewtonQp(current.kappa, current.jacobian, offsets, lower, upper, mu);
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(qp);
    if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) {
      throw std::runtime_error("min-curvature line: Ipopt failed on iteration " +
                               std::to_string(iteration) + " (status " +
                               std::to_string(static_cast<int>(status)) + ")");
    }
    // Ipopt's interior point keeps the answer inside the bounds up to its tolerance: clip.
    Eigen::VectorXd candidate = qp->solution();
    for (Eigen::Index i = 0; i < count; ++i) {
      candidate[i] = std::clamp(candidate[i], lower[static_cast<std::size_t>(i)],
                                upper[static_cast<std::size_t>(i)]);
    }
    const Eigen::VectorXd direction = candidate - offsets;
    // Backtracking on the true cost; any convex combination stays inside the bounds.
    double alpha = 1.0;
    OffsetCurvature trial;
    for (; alpha > 1e-4; alpha *= 0.5) {
      trial = offsetPathCurvature(centre, normals, offsets + alpha * direction);
      if (cost(trial.kappa) <= current_cost) break;
    }
    if (alpha <= 1e-4) {  // no descent left: at a (local) minimum
      result.converged = true;
      break;
    }
    offsets += alpha * direction;
    current = std::move(trial);
    current_cost = cost(current.kappa);
    if (alpha * direction.lpNorm<Eigen::Infinity>() < settings.tolerance_m) {
      result.converged = true;
      break;
    }
  }

  result.cost = current_cost;
  result.line =
      ReferenceLine(track, s, std::vector<double>(offsets.data(), offsets.data() + count));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace kart
