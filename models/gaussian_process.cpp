#include "models/gaussian_process.h"

#include <LBFGSB.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/interrupt.h"

namespace kart {
namespace {

void requireValid(const SeArdHyperparameters& hyper, Eigen::Index dimension) {
  if (hyper.lengthscales.size() != dimension) {
    throw std::invalid_argument("GP: one lengthscale per input needed");
  }
  if (!(hyper.lengthscales.array() > 0.0).all() || !hyper.lengthscales.allFinite() ||
      !(hyper.signal_std > 0.0) || !(hyper.noise_std > 0.0) || !std::isfinite(hyper.signal_std) ||
      !std::isfinite(hyper.noise_std)) {
    throw std::invalid_argument("GP: hyperparameters must be finite and positive");
  }
}

/// The kernel matrix s^2 exp(-1/2 |z_a - z_b|^2) of scaled inputs z = x / l (rows).
Eigen::MatrixXd kernelMatrix(const Eigen::MatrixXd& scaled, double signal_variance) {
  const Eigen::VectorXd norms = scaled.rowwise().squaredNorm();
  Eigen::MatrixXd k = scaled * scaled.transpose();
  k = (-0.5 * ((norms.replicate(1, k.cols()) + norms.transpose().replicate(k.rows(), 1)) - 2.0 * k))
          .array()
          .min(0.0)
          .exp()
          .matrix();
  return signal_variance * k;
}

Eigen::MatrixXd scaledInputs(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& lengthscales) {
  return inputs * lengthscales.cwiseInverse().asDiagonal();
}

}  // namespace

double seArdKernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                   const SeArdHyperparameters& hyper) {
  const double distance = ((a - b).cwiseQuotient(hyper.lengthscales)).squaredNorm();
  return hyper.signal_std * hyper.signal_std * std::exp(-0.5 * distance);
}

GaussianProcess::GaussianProcess(Eigen::MatrixXd inputs, const Eigen::VectorXd& targets,
                                 SeArdHyperparameters hyper, double output_mean)
    : inputs_(std::move(inputs)), hyper_(std::move(hyper)), output_mean_(output_mean) {
  if (inputs_.rows() != targets.size() || inputs_.rows() == 0) {
    throw std::invalid_argument("GP: one target per input row, at least one row");
  }
  requireValid(hyper_, inputs_.cols());
  inverse_lengthscales_ = hyper_.lengthscales.cwiseInverse();
  scaled_inputs_ = scaledInputs(inputs_, hyper_.lengthscales);
  Eigen::MatrixXd k = kernelMatrix(scaled_inputs_, hyper_.signal_std * hyper_.signal_std);
  k.diagonal().array() += hyper_.noise_std * hyper_.noise_std;
  cholesky_.compute(k);
  if (cholesky_.info() != Eigen::Success) {
    throw std::invalid_argument("GP: K + noise is not positive definite");
  }
  alpha_ = cholesky_.solve((targets.array() - output_mean_).matrix());
}

Eigen::VectorXd GaussianProcess::kernelVector(const Eigen::VectorXd& x) const {
  const Eigen::RowVectorXd z = x.cwiseProduct(inverse_lengthscales_).transpose();
  return hyper_.signal_std * hyper_.signal_std *
         ((scaled_inputs_.rowwise() - z).rowwise().squaredNorm() * -0.5).array().exp().matrix();
}

double GaussianProcess::mean(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const Eigen::VectorXd weights = kernelVector(x).cwiseProduct(alpha_);  // alpha_a k_a
  if (gradient != nullptr) {
    // d/dx sum_a alpha_a k_a = -sum_a alpha_a k_a (x - X_a) / l^2
    //                        = -(sum_a w_a z - Z^T w) / l, with z = x / l, Z = X / l.
    const Eigen::VectorXd z = x.cwiseProduct(inverse_lengthscales_);
    *gradient = -(weights.sum() * z - scaled_inputs_.transpose() * weights)
                     .cwiseProduct(inverse_lengthscales_);
  }
  return output_mean_ + weights.sum();
}

double GaussianProcess::variance(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  const Eigen::VectorXd k = kernelVector(x);
  const Eigen::VectorXd v = cholesky_.matrixL().solve(k);
  const double variance = hyper_.signal_std * hyper_.signal_std - v.squaredNorm();
  if (gradient != nullptr) {
    // d/dx (s^2 - k' K^-1 k) = -2 sum_a w_a dk_a/dx, w = K^-1 k, dk_a/dx = -k_a (x - X_a) / l^2:
    // with t_a = w_a k_a, 2 (sum_a t_a z - Z^T t) / l as in mean().
    const Eigen::VectorXd terms = cholesky_.matrixU().solve(v).cwiseProduct(k);
    const Eigen::VectorXd z = x.cwiseProduct(inverse_lengthscales_);
    *gradient =
        2.0 *
        (terms.sum() * z - scaled_inputs_.transpose() * terms).cwiseProduct(inverse_lengthscales_);
    if (variance <= 0.0) gradient->setZero();
  }
  return std::max(0.0, variance);
}

std::vector<int> selectSubsetOfData(const Eigen::MatrixXd& inputs,
                                    const SeArdHyperparameters& hyper, double threshold) {
  requireValid(hyper, inputs.cols());
  const Eigen::Index n = inputs.rows();
  std::vector<int> kept;
  if (n == 0) return kept;
  const double signal_variance = hyper.signal_std * hyper.signal_std;
  const double noise_variance = hyper.noise_std * hyper.noise_std;
  const double limit = threshold * noise_variance;
  const Eigen::MatrixXd scaled = scaledInputs(inputs, hyper.lengthscales);
  // The kept points (scaled) and the lower-triangular factor of K_S + n^2 I, grown row by
  // row (capacity doubled as needed).
  Eigen::Index capacity = std::min<Eigen::Index>(n, 64);
  Eigen::MatrixXd kept_points(capacity, inputs.cols());
  Eigen::MatrixXd factor(capacity, capacity);
  Eigen::VectorXd v;
  for (Eigen::Index candidate = 0; candidate < n; ++candidate) {
    if (candidate % 256 == 0) throwIfInterrupted();
    const auto m = static_cast<Eigen::Index>(kept.size());
    const Eigen::RowVectorXd z = scaled.row(candidate);
    const Eigen::VectorXd k =
        signal_variance * ((kept_points.topRows(m).rowwise() - z).rowwise().squaredNorm() * -0.5)
                              .array()
                              .exp()
                              .matrix();
    v = factor.topLeftCorner(m, m).triangularView<Eigen::Lower>().solve(k);
    const double variance = signal_variance - v.squaredNorm();
    if (m > 0 && !(variance > limit)) continue;
    if (m == capacity) {
      capacity = std::min(n, 2 * capacity);
      Eigen::MatrixXd bigger = Eigen::MatrixXd::Zero(capacity, capacity);
      bigger.topLeftCorner(m, m) = factor.topLeftCorner(m, m);
      factor.swap(bigger);
      Eigen::MatrixXd more_points(capacity, inputs.cols());
      more_points.topRows(m) = kept_points.topRows(m);
      kept_points.swap(more_points);
    }
    kept_points.row(m) = z;
    factor.row(m).head(m) = v.transpose();
    factor(m, m) = std::sqrt(std::max(variance + noise_variance, 1e-300));
    kept.push_back(static_cast<int>(candidate));
  }
  return kept;
}

Eigen::VectorXd logHyperparameters(const SeArdHyperparameters& hyper) {
  Eigen::VectorXd theta(hyper.lengthscales.size() + 2);
  theta.head(hyper.lengthscales.size()) = hyper.lengthscales.array().log();
  theta(theta.size() - 2) = std::log(hyper.signal_std);
  theta(theta.size() - 1) = std::log(hyper.noise_std);
  return theta;
}

SeArdHyperparameters hyperparametersOf(const Eigen::VectorXd& theta) {
  const Eigen::Index d = theta.size() - 2;
  return {theta.head(d).array().exp(), std::exp(theta(d)), std::exp(theta(d + 1))};
}

double logMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                             const Eigen::VectorXd& theta, Eigen::VectorXd* gradient) {
  const SeArdHyperparameters hyper = hyperparametersOf(theta);
  const Eigen::Index n = inputs.rows(), d = inputs.cols();
  const Eigen::MatrixXd scaled = scaledInputs(inputs, hyper.lengthscales);
  const Eigen::MatrixXd k_se = kernelMatrix(scaled, hyper.signal_std * hyper.signal_std);
  Eigen::MatrixXd k = k_se;
  const double noise_variance = hyper.noise_std * hyper.noise_std;
  k.diagonal().array() += noise_variance;
  const Eigen::LLT<Eigen::MatrixXd> cholesky(k);
  if (cholesky.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd alpha = cholesky.solve(targets);
  const double log_determinant = 2.0 * cholesky.matrixLLT().diagonal().array().log().sum();
  const double value = -0.5 * targets.dot(alpha) - 0.5 * log_determinant -
                       0.5 * static_cast<double>(n) * std::log(2.0 * M_PI);
  if (gradient == nullptr) return value;

  // W = alpha alpha^T - K^-1; dL/dtheta_j = 1/2 sum_ab W_ab (dK/dtheta_j)_ab.
  Eigen::MatrixXd w = -cholesky.solve(Eigen::MatrixXd::Identity(n, n));
  w.noalias() += alpha * alpha.transpose();
  const Eigen::MatrixXd m = w.cwiseProduct(k_se);
  const Eigen::VectorXd row_sums = m.rowwise().sum();
  gradient->resize(d + 2);
  for (Eigen::Index i = 0; i < d; ++i) {
    // dK/dlog l_i = K_se (z_ai - z_bi)^2; sum_ab M_ab (z_a - z_b)^2 = 2 z^T diag(M 1) z
    // - 2 z^T M z for symmetric M.
    const Eigen::VectorXd z = scaled.col(i);
    (*gradient)(i) = 0.5 * (2.0 * z.cwiseAbs2().dot(row_sums) - 2.0 * z.dot(m * z));
  }
  (*gradient)(d) = m.sum();                         // dK/dlog s = 2 K_se
  (*gradient)(d + 1) = noise_variance * w.trace();  // dK/dlog n = 2 n^2 I
  return value;
}

GpTrainingResult trainGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                                      const GpTrainingSettings& settings) {
  const auto begin = std::chrono::steady_clock::now();
  if (inputs.rows() != targets.size() || inputs.rows() < 2) {
    throw std::invalid_argument("GP training: one target per input row, at least two rows");
  }
  const Eigen::Index d = inputs.cols();
  // Normalise: inputs to unit standard deviation (the SE kernel ignores shifts), targets
  // centred and scaled.
  const Eigen::VectorXd input_mean = inputs.colwise().mean();
  Eigen::VectorXd input_std =
      ((inputs.rowwise() - input_mean.transpose()).cwiseAbs2().colwise().mean()).cwiseSqrt();
  for (Eigen::Index i = 0; i < d; ++i) {
    if (!(input_std(i) > 1e-12)) input_std(i) = 1.0;
  }
  const double target_mean = targets.mean();
  double target_std = std::sqrt((targets.array() - target_mean).square().mean());
  if (!(target_std > 1e-12)) target_std = 1.0;

  // The points the likelihood is fitted on.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(inputs.rows()));
  std::iota(order.begin(), order.end(), 0);
  if (static_cast<Eigen::Index>(order.size()) > settings.max_points) {
    std::mt19937_64 random(static_cast<std::uint64_t>(settings.seed));
    std::shuffle(order.begin(), order.end(), random);
    order.resize(static_cast<std::size_t>(settings.max_points));
    std::sort(order.begin(), order.end());
  }
  const auto n = static_cast<Eigen::Index>(order.size());
  Eigen::MatrixXd x(n, d);
  Eigen::VectorXd y(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    x.row(r) = (inputs.row(order[r]) - input_mean.transpose()).cwiseQuotient(input_std.transpose());
    y(r) = (targets(order[r]) - target_mean) / target_std;
  }

  Eigen::VectorXd lower(d + 2), upper(d + 2), theta(d + 2);
  lower.head(d).setConstant(std::log(settings.min_lengthscale));
  upper.head(d).setConstant(std::log(settings.max_lengthscale));
  lower(d) = std::log(1e-2);
  upper(d) = std::log(1e2);
  const double min_noise = std::min(settings.min_noise_std / target_std, 0.99);
  lower(d + 1) = std::log(min_noise);
  upper(d + 1) = std::log(1.0);
  theta.head(d).setZero();
  theta(d) = 0.0;
  theta(d + 1) = std::log(std::max(0.1, 1.5 * min_noise));
  theta = theta.cwiseMax(lower).cwiseMin(upper);

  GpTrainingResult result;
  if (settings.optimiser == GpOptimiser::kMinibatch) {
    // Adam on the mean log likelihood of mini-batches of every point (the paper's way).
    Eigen::MatrixXd all(inputs.rows(), d);
    Eigen::VectorXd all_targets(inputs.rows());
    for (Eigen::Index r = 0; r < inputs.rows(); ++r) {
      all.row(r) = (inputs.row(r) - input_mean.transpose()).cwiseQuotient(input_std.transpose());
      all_targets(r) = (targets(r) - target_mean) / target_std;
    }
    std::vector<Eigen::Index> rows(static_cast<std::size_t>(inputs.rows()));
    std::iota(rows.begin(), rows.end(), 0);
    std::mt19937_64 random(static_cast<std::uint64_t>(settings.seed));
    Eigen::VectorXd first = Eigen::VectorXd::Zero(d + 2), second = Eigen::VectorXd::Zero(d + 2);
    Eigen::VectorXd gradient;
    const auto batch = static_cast<std::size_t>(std::max(2, settings.batch_size));
    long step = 0;
    for (int epoch = 0; epoch < settings.epochs; ++epoch) {
      std::shuffle(rows.begin(), rows.end(), random);
      for (std::size_t begin_row = 0; begin_row + 1 < rows.size(); begin_row += batch) {
        const auto size = static_cast<Eigen::Index>(std::min(batch, rows.size() - begin_row));
        if (size < 2) break;
        Eigen::MatrixXd xb(size, d);
        Eigen::VectorXd yb(size);
        for (Eigen::Index r = 0; r < size; ++r) {
          xb.row(r) = all.row(rows[begin_row + static_cast<std::size_t>(r)]);
          yb(r) = all_targets(rows[begin_row + static_cast<std::size_t>(r)]);
        }
        throwIfInterrupted();
        if (!std::isfinite(logMarginalLikelihood(xb, yb, theta, &gradient))) continue;
        gradient /= static_cast<double>(size);  // ascend the mean log likelihood
        ++step;
        first = 0.9 * first + 0.1 * gradient;
        second = 0.999 * second + 0.001 * gradient.cwiseAbs2();
        const double t = static_cast<double>(step);
        const Eigen::VectorXd first_hat = first / (1.0 - std::pow(0.9, t));
        const Eigen::VectorXd second_hat = second / (1.0 - std::pow(0.999, t));
        theta += settings.learning_rate *
                 first_hat.cwiseQuotient((second_hat.cwiseSqrt().array() + 1e-8).matrix());
        theta = theta.cwiseMax(lower).cwiseMin(upper);
      }
    }
    result.iterations = static_cast<int>(step);
  } else {
    auto objective = [&](const Eigen::VectorXd& t, Eigen::VectorXd& gradient) {
      throwIfInterrupted();
      const double value = logMarginalLikelihood(x, y, t, &gradient);
      if (!std::isfinite(value)) {
        gradient.setZero(t.size());
        return std::numeric_limits<double>::max();
      }
      gradient *= -1.0 / static_cast<double>(n);
      return -value / static_cast<double>(n);
    };
    LBFGSpp::LBFGSBParam<double> param;
    param.max_iterations = settings.max_iterations;
    param.epsilon = 1e-5;
    LBFGSpp::LBFGSBSolver<double> solver(param);
    double best = 0.0;
    try {
      result.iterations = solver.minimize(objective, theta, best, lower, upper);
    } catch (const std::runtime_error&) {
      // LBFGS++ gives up when the line search cannot progress: theta is its best point.
    }
  }
  const SeArdHyperparameters normalised = hyperparametersOf(theta);
  result.hyper.lengthscales = normalised.lengthscales.cwiseProduct(input_std);
  result.hyper.signal_std = normalised.signal_std * target_std;
  result.hyper.noise_std = normalised.noise_std * target_std;
  result.output_mean = target_mean;
  result.log_likelihood = logMarginalLikelihood(x, y, theta);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  return result;
}

}  // namespace kart
