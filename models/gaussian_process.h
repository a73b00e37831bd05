#pragma once
// Gaussian-process regression with the squared-exponential ARD kernel (docs/method.md, step 3):
//   k(a, b) = s^2 exp(-1/2 sum_i ((a_i - b_i) / l_i)^2),
//   mean(x) = m + k(x, X) alpha,  alpha = (K + n^2 I)^-1 (y - m),
//   var(x)  = s^2 - k(x, X) (K + n^2 I)^-1 k(X, x),
// the log marginal likelihood with its analytic gradient, and hyperparameter training by
// L-BFGS-B (LBFGS++) on normalised data. Everything here is in the units it is given.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/enum_names.h"

namespace kart {

/// SE-ARD hyperparameters: one lengthscale per input, the signal and the noise standard
/// deviations (all > 0).
struct SeArdHyperparameters {
  Eigen::VectorXd lengthscales;
  double signal_std = 1.0;
  double noise_std = 0.1;
};

/// The kernel k(a, b).
double seArdKernel(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                   const SeArdHyperparameters& hyper);

/// A GP conditioned on a fixed set of points: `inputs` (one row per point), `targets`, a
/// constant prior mean `output_mean`. Immutable.
class GaussianProcess {
 public:
  /// Throws std::invalid_argument for mismatched sizes or non-positive hyperparameters.
  GaussianProcess(Eigen::MatrixXd inputs, const Eigen::VectorXd& targets,
                  SeArdHyperparameters hyper, double output_mean);

  /// The posterior mean at x; with `gradient` non-null also d mean / d x.
  double mean(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;
  /// The posterior variance of the latent function at x (without the noise), >= 0; with
  /// `gradient` non-null also d variance / d x.
  double variance(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;
  /// The kernel vector k(X, x).
  Eigen::VectorXd kernelVector(const Eigen::VectorXd& x) const;

  const Eigen::MatrixXd& inputs() const { return inputs_; }
  const Eigen::VectorXd& alpha() const { return alpha_; }
  const SeArdHyperparameters& hyperparameters() const { return hyper_; }
  double outputMean() const { return output_mean_; }

 private:
  Eigen::MatrixXd inputs_;
  Eigen::MatrixXd scaled_inputs_;  // inputs / lengthscales, row by row
  SeArdHyperparameters hyper_;
  double output_mean_;
  Eigen::VectorXd inverse_lengthscales_;
  Eigen::LLT<Eigen::MatrixXd> cholesky_;  // of K + n^2 I
  Eigen::VectorXd alpha_;
};

/// Subset of Data (the paper's offline reduction): goes through the points in order and
/// keeps a point if the latent posterior variance there, given the points kept so far, is
/// above `threshold` times sigma_n^2. The first point is always kept. The Cholesky factor
/// of the kept set grows by one row per kept point, so each candidate costs O(m^2).
/// Returns the kept row indices, increasing.
std::vector<int> selectSubsetOfData(const Eigen::MatrixXd& inputs,
                                    const SeArdHyperparameters& hyper, double threshold);

/// The log-hyperparameters theta = [log l_1 .. log l_d, log s, log n].
Eigen::VectorXd logHyperparameters(const SeArdHyperparameters& hyper);
/// The hyperparameters of theta.
SeArdHyperparameters hyperparametersOf(const Eigen::VectorXd& theta);

/// log p(y | X, theta) for zero prior mean; with `gradient` non-null also its gradient with
/// respect to theta (analytic: 1/2 tr((alpha alpha^T - K^-1) dK/dtheta)). Returns -inf if
/// K + n^2 I is not positive definite.
double logMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                             const Eigen::VectorXd& theta, Eigen::VectorXd* gradient = nullptr);

/// How the marginal likelihood is maximised.
enum class GpOptimiser {
  kLbfgsb,     ///< the likelihood of max_points points, L-BFGS-B with bounds
  kMinibatch,  ///< the paper's: Adam on the likelihood of mini-batches of all the points
};

template <>
struct EnumNames<GpOptimiser> {
  static constexpr std::pair<GpOptimiser, std::string_view> kValues[] = {
      {GpOptimiser::kLbfgsb, "lbfgsb"}, {GpOptimiser::kMinibatch, "minibatch"}};
};

/// How hyperparameters are trained.
struct GpTrainingSettings {
  double min_noise_std = 0.15;    ///< sigma_n >= this, in the output's physical unit
  double min_lengthscale = 1e-2;  ///< in units of the input's standard deviation
  /// The same, above: longer lengthscales make a GP a near-linear trend across its data
  /// that extrapolates with little variance (docs/gp.md). The paper's pipeline: 1e2.
  double max_lengthscale = 3.0;
  int max_points = 1000;     ///< the likelihood is fitted on at most this many points
  int max_iterations = 200;  ///< L-BFGS-B iterations at most
  int seed = 1;              ///< for choosing the points when there are more
  GpOptimiser optimiser = GpOptimiser::kLbfgsb;
  int batch_size = 100;         ///< mini-batch: points per batch (paper: 100)
  int epochs = 400;             ///< mini-batch: passes over the data (paper: 400)
  double learning_rate = 1e-3;  ///< mini-batch: Adam's step (paper: 0.001)

  template <class Visitor>
  void visit(Visitor& v) {
    v("min_noise_std", min_noise_std, "lower bound on sigma_n, physical units");
    v("min_lengthscale", min_lengthscale, "lower bound on l_i / std(x_i)");
    v("max_lengthscale", max_lengthscale, "upper bound on l_i / std(x_i)");
    v("max_points", max_points, "points the likelihood is fitted on at most");
    v("max_iterations", max_iterations, "L-BFGS-B iterations at most");
    v("seed", seed, "seed of the choice of points (and of the batches)");
    v("optimiser", optimiser, "lbfgsb | minibatch (the paper's Adam on mini-batches)");
    v("batch_size", batch_size, "mini-batch: points per batch");
    v("epochs", epochs, "mini-batch: passes over the data");
    v("learning_rate", learning_rate, "mini-batch: Adam step");
  }
};

/// What training gives: hyperparameters and prior mean in physical units.
struct GpTrainingResult {
  SeArdHyperparameters hyper;
  double output_mean = 0.0;
  double log_likelihood = 0.0;  ///< at the optimum, on the normalised fitting points
  int iterations = 0;
  double seconds = 0.0;
};

/// Fits SE-ARD hyperparameters to (inputs, targets) by maximising the marginal likelihood
/// on normalised data (inputs and targets scaled to unit variance, targets centred),
/// returned in physical units. Throws std::invalid_argument for empty or mismatched data.
GpTrainingResult trainGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                                      const GpTrainingSettings& settings = {});

}  // namespace kart
