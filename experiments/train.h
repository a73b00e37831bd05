#pragma once
// Training the GP model (docs/method.md, step 3): both outputs' hyperparameters by marginal
// likelihood, the Subset of Data, the model file, and the paper's comparison table
// (Tab. sim_comp_err) on validation data: nominal model vs SoD GP vs NN local GP.

#include <string>
#include <vector>

#include "common/range.h"
#include "models/gaussian_process.h"
#include "models/gp_model_file.h"
#include "models/kart_params.h"

namespace kart::experiments {

/// Settings of `kart train`.
struct TrainConfig {
  GpTrainingSettings training;
  double sod_threshold = 1.0;  ///< keep a point if its posterior variance > this sigma_n^2
  int t_nn_dvy = 30;           ///< neighbours of the local GP of dvy/dt (paper: 30)
  int t_nn_dyaw_rate = 50;     ///< of d yaw_rate/dt (paper: 50)
  /// "zero": the GPs learn the accelerations (the paper's black box); "nominal": they learn
  /// what the nominal model of the kart file gets wrong (grey box, PriorPlusGpModel).
  GpPrior prior = GpPrior::kZero;
  /// Whether every sample is also trained on mirrored (ours; false: the paper's): the kart
  /// is left-right symmetric, so (vx, -vy, -r, acc, -steer, -tv) has the accelerations
  /// (-dvy/dt, -d yaw_rate/dt); it separates what one driver's data confound (docs/gp.md).
  bool mirror = true;

  template <class Visitor>
  void visit(Visitor& v) {
    v("training", training, "marginal-likelihood fit");
    v("prior", prior, "zero (black box, the paper's) or nominal (GP of the nominal's residual)");
    v("mirror", mirror, "train on every sample mirrored left-right too (ours; false: the paper's)");
    v("sod_threshold", sod_threshold, "SoD: keep points whose variance exceeds this sigma_n^2",
      Range{0, 1e6});
    v("t_nn_dvy", t_nn_dvy, "nearest neighbours of the dvy/dt local GP", Range{1, 1000});
    v("t_nn_dyaw_rate", t_nn_dyaw_rate, "nearest neighbours of the d yaw_rate/dt local GP",
      Range{1, 1000});
  }
};

/// Inputs and targets read from a data set CSV (columns by name; others ignored).
struct GpData {
  Eigen::MatrixXd inputs;  ///< vx, vy, yaw_rate, acc_cmd, steer, tv
  Eigen::VectorXd dvy, dyaw_rate;
  Eigen::VectorXd true_dvy, true_dyaw_rate;  ///< empty when the file has no truth columns
};

/// Reads a data set (as written by `kart collect`). Throws InputError, with the line, for a
/// missing column or a value outside kGpInputRanges / kGpTargetRange.
GpData loadGpData(const std::string& path);

/// The data sets one after another (the truth kept only if every set has it).
GpData concatenateGpData(const std::vector<GpData>& sets);

/// The samples followed by their mirror images: vy, yaw rate, steering and torque
/// vectoring negated in the inputs, and the accelerations (and their truth) negated.
GpData mirroredGpData(const GpData& data);

/// RMSE of one model on one output set.
struct OutputErrors {
  double dvy = 0.0;
  double dyaw_rate = 0.0;
};

/// What training gives.
struct TrainReport {
  GpModelFile model;
  OutputErrors nominal, sod, nn;                    ///< against the validation targets
  OutputErrors nominal_truth, sod_truth, nn_truth;  ///< against the truth, if present
  bool has_truth = false;
  GpTrainingResult dvy_training, dyaw_rate_training;
  int train_samples = 0, validation_samples = 0;
  double train_seconds = 0.0;
};

/// Trains both GPs on `train` (on the nominal model's residual for prior "nominal", the
/// nominal model of `params`), reduces them by SoD and compares nominal, SoD and NN on
/// `validation` (each GP added to its prior). With `hyperparameters` (a model of the same
/// prior) its hyperparameters and prior means are kept and only the data are new.
TrainReport trainGpModel(const GpData& train, const GpData& validation, const KartParams& params,
                         const TrainConfig& config, const GpModelFile* hyperparameters = nullptr);

/// The report as JSON (train_report.json) and as a Markdown table, with the paper's
/// numbers (Tab. sim_comp_err) beside ours.
nlohmann::json trainReportJson(const TrainReport& report);
std::string trainReportMarkdown(const TrainReport& report);

/// Writes the model to `model_path` and train_report.json and train_report.md beside it,
/// each atomically (the folder is created).
void writeTrainOutputs(const TrainReport& report, const std::string& model_path);

}  // namespace kart::experiments
