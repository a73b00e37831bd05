#pragma once
// The GP model file, format "kart-gp/1" (JSON, physical units), and the acceleration models
// made from it. Anyone can evaluate such a file with a few lines of numpy:
//   k(a, b) = s^2 exp(-1/2 sum_i ((a_i - b_i) / l_i)^2),  mean(x) = m + k(x, X_sod) alpha.
//
//   {"format": "kart-gp/1",
//    "inputs": ["vx", "vy", "yaw_rate", "acc_cmd", "steer", "tv"],
//    "outputs": {"dvy": GP, "dyaw_rate": GP}, "prior": "zero" | "nominal", ...extra keys...}
//   (with "prior": "nominal" the outputs are added to the nominal model's accelerations)
//   GP = {"kernel": "se-ard", "lengthscales": [6], "signal_std": s, "noise_std": n,
//         "output_mean": m, "sod_inputs": [[6], ...], "sod_targets": [...],
//         "alpha": [...], "t_nn": k, "data_std": d (optional)}

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "common/enum_names.h"
#include "common/range.h"
#include "models/acceleration_model.h"
#include "models/gaussian_process.h"
#include "models/local_gp.h"

namespace kart {

/// One output's GP as stored: hyperparameters, prior mean, the SoD set and its alpha.
struct GpOutputModel {
  SeArdHyperparameters hyper;
  double output_mean = 0.0;
  Eigen::MatrixXd sod_inputs;  ///< one row per point, columns as kGpInputNames
  Eigen::VectorXd sod_targets;
  Eigen::VectorXd alpha;  ///< (K + n^2 I)^-1 (y - m) on the SoD set
  int t_nn = 30;          ///< neighbours of the local GP
  /// The SoD GP's mean posterior std (latent, without the noise) over the data it was
  /// trained on, in the output's unit: how certain the model is where it has data. Files
  /// without it (key "data_std") take noise_std, which bounds the std at every point SoD
  /// left out at its default threshold.
  double data_std = 0.0;
};

/// What the GPs' outputs are added to.
enum class GpPrior {
  kZero,     ///< nothing: the GPs are the accelerations (the paper's black box)
  kNominal,  ///< the nominal model of the kart raced with: the GPs are its residual (grey box)
};

template <>
struct EnumNames<GpPrior> {
  static constexpr std::pair<GpPrior, std::string_view> kValues[] = {
      {GpPrior::kZero, "zero"}, {GpPrior::kNominal, "nominal"}};
};

/// The bounds loadGpModel() accepts: lengthscales, signal_std and noise_std within
/// [kGpFileMinScale, kGpFileMaxScale] (in the units of their input or output), output_mean,
/// inputs and targets within +-kGpFileMaxValue.
inline constexpr double kGpFileMinScale = 1e-6;
inline constexpr double kGpFileMaxScale = 1e6;
inline constexpr double kGpFileMaxValue = 1e6;

/// The whole model file.
struct GpModelFile {
  GpOutputModel dvy;               ///< dvy/dt [m/s^2] (or its residual)
  GpOutputModel dyaw_rate;         ///< d yaw_rate/dt [rad/s^2] (or its residual)
  GpPrior prior = GpPrior::kZero;  ///< file key "prior": "zero" (or absent) or "nominal"
  nlohmann::json extra = nlohmann::json::object();  ///< training settings, provenance, ...
};

/// The input names, in the order of AccelerationInput.
inline const char* const kGpInputNames[6] = {"vx", "vy", "yaw_rate", "acc_cmd", "steer", "tv"};

/// The physically possible values of each input, in the order of kGpInputNames [m/s, m/s,
/// rad/s, m/s^2, rad, m/s^2]: a kart neither drives at 50 m/s (180 km/h) nor turns at 20 rad/s,
/// and a steering angle is within half a turn. A data set outside them is refused as an input
/// error, not trained on.
inline constexpr Range kGpInputRanges[6] = {{-50, 50}, {-50, 50},   {-20, 20},
                                            {-50, 50}, {-3.2, 3.2}, {-50, 50}};

/// The physically possible values of the targets dvy/dt [m/s^2] and d yaw_rate/dt [rad/s^2]
/// (100 g of lateral acceleration is far beyond any tyre).
inline constexpr Range kGpTargetRange{-1000, 1000};

/// The two outputs' means as an AccelerationOutput, and with `jacobian` non-null their
/// gradients as its rows.
AccelerationOutput stackGpOutputs(double dvy, double dyaw_rate,
                                  const Eigen::Ref<const Eigen::VectorXd>& dvy_gradient,
                                  const Eigen::Ref<const Eigen::VectorXd>& dyaw_rate_gradient,
                                  AccelerationJacobian* jacobian);

/// The two outputs' standard deviations from their variances, and with `jacobian` non-null
/// their gradients from the variances' (d std = d variance / (2 std), 0 where std is 0).
AccelerationOutput stackGpStandardDeviations(
    double dvy_variance, double dyaw_rate_variance,
    const Eigen::Ref<const Eigen::VectorXd>& dvy_variance_gradient,
    const Eigen::Ref<const Eigen::VectorXd>& dyaw_rate_variance_gradient,
    AccelerationJacobian* jacobian);

/// Makes the stored model of an output from its SoD set (alpha computed here), with
/// data_std over `data` (the inputs it was trained on; null: noise_std).
GpOutputModel makeGpOutputModel(Eigen::MatrixXd sod_inputs, Eigen::VectorXd sod_targets,
                                const SeArdHyperparameters& hyper, double output_mean, int t_nn,
                                const Eigen::MatrixXd* data = nullptr);

/// One output's whole offline pipeline: hyperparameters by marginal likelihood on
/// (inputs, targets), the Subset of Data at `sod_threshold` sigma_n^2, the stored model.
/// With `training` non-null also what the fit gave. With `fixed` non-null its
/// hyperparameters and prior mean are taken instead of fitted (`training` then says so,
/// with no iterations).
GpOutputModel fitGpOutputModel(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                               const GpTrainingSettings& settings, double sod_threshold, int t_nn,
                               GpTrainingResult* training = nullptr,
                               const GpOutputModel* fixed = nullptr);

/// Reads a model file. Throws InputError naming the file and the field at fault (e.g.
/// "outputs.dvy.lengthscales[2]: must be positive"): wrong format tag, missing keys, wrong
/// sizes, non-finite numbers, numbers outside the bounds above, an alpha that does not
/// belong to the SoD set, a kernel matrix there that is not positive definite, a posterior
/// that is not finite at an SoD input.
GpModelFile loadGpModel(const std::string& path);

/// The model as JSON text.
nlohmann::json gpModelJson(const GpModelFile& model);

/// Writes a model file atomically.
void saveGpModel(const std::string& path, const GpModelFile& model);

/// The GP on the whole SoD set as an acceleration model. Immutable, thread-safe.
class SodGpModel final : public AccelerationModel {
 public:
  explicit SodGpModel(const GpModelFile& model);
  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian = nullptr) const override;
  std::string name() const override { return "gp-sod"; }
  bool hasUncertainty() const override { return true; }
  AccelerationOutput standardDeviation(const AccelerationInput& input,
                                       AccelerationJacobian* jacobian = nullptr) const override;

 private:
  GaussianProcess dvy_, dyaw_rate_;
};

/// The nearest-neighbour local GPs as an acceleration model: each evaluation takes the
/// T_NN nearest SoD points of its input. Holds one workspace behind a mutex (safe, but
/// serial across threads; the LbNMPC keeps one workspace per node instead).
class NearestNeighbourGpModel final : public AccelerationModel {
 public:
  explicit NearestNeighbourGpModel(const GpModelFile& model);
  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian = nullptr) const override;
  std::string name() const override { return "gp-nn"; }
  bool hasUncertainty() const override { return true; }
  AccelerationOutput standardDeviation(const AccelerationInput& input,
                                       AccelerationJacobian* jacobian = nullptr) const override;

 private:
  NearestNeighbourGp dvy_, dyaw_rate_;
  mutable std::mutex mutex_;
  mutable LocalGpWorkspace dvy_workspace_, dyaw_rate_workspace_;
};

}  // namespace kart
