#include "models/gp_model_file.h"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "common/json_file.h"

namespace kart {
namespace {

GpOutputModel readOutput(const JsonFieldReader& r, const nlohmann::json& node,
                         const std::string& path) {
  const auto field = [&](const std::string& key) { return JsonFieldReader::join(path, key); };
  const nlohmann::json& kernel = r.member(node, "kernel", path);
  if (!kernel.is_string() || kernel.get<std::string>() != "se-ard") {
    r.fail(field("kernel"), "must be \"se-ard\"");
  }
  GpOutputModel out;
  out.hyper.lengthscales =
      r.vector(r.member(node, "lengthscales", path), field("lengthscales"), 6, true);
  out.hyper.signal_std = r.number(r.member(node, "signal_std", path), field("signal_std"), true);
  out.hyper.noise_std = r.number(r.member(node, "noise_std", path), field("noise_std"), true);
  out.output_mean = r.number(r.member(node, "output_mean", path), field("output_mean"), false);
  const nlohmann::json& inputs = r.member(node, "sod_inputs", path);
  if (!inputs.is_array() || inputs.empty()) {
    r.fail(field("sod_inputs"), "must be a non-empty array");
  }
  out.sod_inputs.resize(static_cast<Eigen::Index>(inputs.size()), 6);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    out.sod_inputs.row(static_cast<Eigen::Index>(i)) =
        r.vector(inputs[i], field("sod_inputs") + "[" + std::to_string(i) + "]", 6, false)
            .transpose();
  }
  const auto m = out.sod_inputs.rows();
  out.sod_targets = r.vector(r.member(node, "sod_targets", path), field("sod_targets"), m, false);
  out.alpha = r.vector(r.member(node, "alpha", path), field("alpha"), m, false);
  const nlohmann::json& t_nn = r.member(node, "t_nn", path);
  if (!t_nn.is_number_integer() || t_nn.get<long>() < 1) {
    r.fail(field("t_nn"), "must be a whole number >= 1");
  }
  out.t_nn = t_nn.get<int>();
  out.data_std = node.contains("data_std") ? r.number(node.at("data_std"), field("data_std"), true)
                                           : out.hyper.noise_std;
  // Physical bounds: inputs and accelerations of a kart, hyperparameters a GP of them can
  // have. Beyond them the kernel's arithmetic overflows (1/l^2, s^2) or underflows.
  const auto within = [&](const Eigen::Ref<const Eigen::MatrixXd>& values, double low, double high,
                          const std::string& key) {
    if (!(values.array() >= low).all() || !(values.array() <= high).all()) {
      std::ostringstream reason;
      reason << "must be within [" << low << ", " << high << "]";
      r.fail(field(key), reason.str());
    }
  };
  within(out.hyper.lengthscales, kGpFileMinScale, kGpFileMaxScale, "lengthscales");
  within(Eigen::Matrix<double, 1, 1>(out.hyper.signal_std), kGpFileMinScale, kGpFileMaxScale,
         "signal_std");
  within(Eigen::Matrix<double, 1, 1>(out.hyper.noise_std), kGpFileMinScale, kGpFileMaxScale,
         "noise_std");
  within(Eigen::Matrix<double, 1, 1>(out.output_mean), -kGpFileMaxValue, kGpFileMaxValue,
         "output_mean");
  within(out.sod_inputs, -kGpFileMaxValue, kGpFileMaxValue, "sod_inputs");
  within(out.sod_targets, -kGpFileMaxValue, kGpFileMaxValue, "sod_targets");
  // The model must be evaluated, not only parsed: the stored alpha must be the SoD set's
  // (recomputed by a Cholesky factorisation that must succeed), and the posterior at the
  // SoD inputs finite.
  std::optional<GaussianProcess> gp;
  try {
    gp.emplace(out.sod_inputs, out.sod_targets, out.hyper, out.output_mean);
  } catch (const std::invalid_argument&) {
    r.fail(field("alpha"),
           "the kernel matrix K + noise_std^2 I at sod_inputs is not positive "
           "definite (lengthscales, signal_std, noise_std)");
  }
  const double scale = std::max(1.0, gp->alpha().cwiseAbs().maxCoeff());
  if (!gp->alpha().allFinite() ||
      !((gp->alpha() - out.alpha).cwiseAbs().maxCoeff() <= 1e-6 * scale)) {
    r.fail(field("alpha"), "does not match (K + noise_std^2 I)^-1 (sod_targets - output_mean)");
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::VectorXd x = out.sod_inputs.row(i).transpose();
    if (!std::isfinite(gp->mean(x)) || !std::isfinite(gp->variance(x))) {
      r.fail(field("sod_inputs") + "[" + std::to_string(i) + "]",
             "the model's posterior there is not finite");
    }
  }
  return out;
}

nlohmann::json outputJson(const GpOutputModel& o) {
  nlohmann::json inputs = nlohmann::json::array();
  for (Eigen::Index i = 0; i < o.sod_inputs.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < o.sod_inputs.cols(); ++j) row.push_back(o.sod_inputs(i, j));
    inputs.push_back(row);
  }
  auto list = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  return {{"kernel", "se-ard"},
          {"lengthscales", list(o.hyper.lengthscales)},
          {"signal_std", o.hyper.signal_std},
          {"noise_std", o.hyper.noise_std},
          {"output_mean", o.output_mean},
          {"sod_inputs", inputs},
          {"sod_targets", list(o.sod_targets)},
          {"alpha", list(o.alpha)},
          {"t_nn", o.t_nn},
          {"data_std", o.data_std}};
}

}  // namespace

AccelerationOutput stackGpOutputs(double dvy, double dyaw_rate,
                                  const Eigen::Ref<const Eigen::VectorXd>& dvy_gradient,
                                  const Eigen::Ref<const Eigen::VectorXd>& dyaw_rate_gradient,
                                  AccelerationJacobian* jacobian) {
  if (jacobian != nullptr) {
    jacobian->row(0) = dvy_gradient.transpose();
    jacobian->row(1) = dyaw_rate_gradient.transpose();
  }
  return {dvy, dyaw_rate};
}

AccelerationOutput stackGpStandardDeviations(
    double dvy_variance, double dyaw_rate_variance,
    const Eigen::Ref<const Eigen::VectorXd>& dvy_variance_gradient,
    const Eigen::Ref<const Eigen::VectorXd>& dyaw_rate_variance_gradient,
    AccelerationJacobian* jacobian) {
  AccelerationOutput deviation(std::sqrt(dvy_variance), std::sqrt(dyaw_rate_variance));
  if (jacobian != nullptr) {
    jacobian->setZero();
    if (deviation(0) > 0.0) jacobian->row(0) = dvy_variance_gradient / (2.0 * deviation(0));
    if (deviation(1) > 0.0) {
      jacobian->row(1) = dyaw_rate_variance_gradient / (2.0 * deviation(1));
    }
  }
  return deviation;
}

GpOutputModel makeGpOutputModel(Eigen::MatrixXd sod_inputs, Eigen::VectorXd sod_targets,
                                const SeArdHyperparameters& hyper, double output_mean, int t_nn,
                                const Eigen::MatrixXd* data) {
  GpOutputModel out;
  out.hyper = hyper;
  out.output_mean = output_mean;
  out.t_nn = t_nn;
  const GaussianProcess gp(sod_inputs, sod_targets, hyper, output_mean);
  out.alpha = gp.alpha();
  out.data_std = hyper.noise_std;
  if (data != nullptr && data->rows() > 0) {
    // At most kDataStdPoints of the data, evenly spread.
    constexpr Eigen::Index kDataStdPoints = 2000;
    const Eigen::Index stride = (data->rows() + kDataStdPoints - 1) / kDataStdPoints;
    double sum = 0.0;
    Eigen::Index count = 0;
    for (Eigen::Index i = 0; i < data->rows(); i += stride, ++count) {
      if (count % 256 == 0) throwIfInterrupted();
      sum += std::sqrt(gp.variance(data->row(i).transpose()));
    }
    out.data_std = sum / static_cast<double>(count);
  }
  out.sod_inputs = std::move(sod_inputs);
  out.sod_targets = std::move(sod_targets);
  return out;
}

GpOutputModel fitGpOutputModel(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& targets,
                               const GpTrainingSettings& settings, double sod_threshold, int t_nn,
                               GpTrainingResult* training, const GpOutputModel* fixed) {
  GpTrainingResult fit;
  if (fixed != nullptr) {
    fit.hyper = fixed->hyper;
    fit.output_mean = fixed->output_mean;
  } else {
    fit = trainGaussianProcess(inputs, targets, settings);
  }
  if (training != nullptr) *training = fit;
  const std::vector<int> kept = selectSubsetOfData(inputs, fit.hyper, sod_threshold);
  Eigen::MatrixXd sod_inputs(static_cast<Eigen::Index>(kept.size()), inputs.cols());
  Eigen::VectorXd sod_targets(static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) {
    sod_inputs.row(static_cast<Eigen::Index>(i)) = inputs.row(kept[i]);
    sod_targets(static_cast<Eigen::Index>(i)) = targets(kept[i]);
  }
  return makeGpOutputModel(std::move(sod_inputs), std::move(sod_targets), fit.hyper,
                           fit.output_mean, t_nn, &inputs);
}

GpModelFile loadGpModel(const std::string& path) {
  const nlohmann::json document = readJsonFile(path);
  const JsonFieldReader r(path);
  const nlohmann::json& format = r.member(document, "format", "");
  if (!format.is_string() || format.get<std::string>() != "kart-gp/1") {
    r.fail("format", "must be \"kart-gp/1\"");
  }
  const nlohmann::json& inputs = r.member(document, "inputs", "");
  if (!inputs.is_array() || inputs.size() != 6) r.fail("inputs", "must list the 6 input names");
  for (std::size_t i = 0; i < 6; ++i) {
    if (!inputs[i].is_string() || inputs[i].get<std::string>() != kGpInputNames[i]) {
      r.fail("inputs[" + std::to_string(i) + "]",
             std::string("must be \"") + kGpInputNames[i] + "\"");
    }
  }
  const nlohmann::json& outputs = r.member(document, "outputs", "");
  GpModelFile model;
  model.dvy = readOutput(r, r.member(outputs, "dvy", "outputs"), "outputs.dvy");
  model.dyaw_rate = readOutput(r, r.member(outputs, "dyaw_rate", "outputs"), "outputs.dyaw_rate");
  if (document.contains("prior")) {
    const nlohmann::json& prior = document.at("prior");
    const std::optional<GpPrior> parsed =
        prior.is_string() ? parseEnum<GpPrior>(prior.get<std::string>()) : std::nullopt;
    if (!parsed) r.fail("prior", "must be \"zero\" or \"nominal\"");
    model.prior = *parsed;
  }
  for (const auto& [key, value] : document.items()) {
    if (key != "format" && key != "inputs" && key != "outputs" && key != "prior") {
      model.extra[key] = value;
    }
  }
  return model;
}

nlohmann::json gpModelJson(const GpModelFile& model) {
  nlohmann::json document = model.extra.is_object() ? model.extra : nlohmann::json::object();
  document["format"] = "kart-gp/1";
  document["prior"] = std::string(enumName(model.prior));
  document["inputs"] = std::vector<std::string>(std::begin(kGpInputNames), std::end(kGpInputNames));
  document["outputs"] = {{"dvy", outputJson(model.dvy)},
                         {"dyaw_rate", outputJson(model.dyaw_rate)}};
  return document;
}

void saveGpModel(const std::string& path, const GpModelFile& model) {
  const nlohmann::json document = gpModelJson(model);
  writeFileAtomically(path, [&](std::ostream& out) { out << document.dump(1) << '\n'; });
}

SodGpModel::SodGpModel(const GpModelFile& m)
    : dvy_(m.dvy.sod_inputs, m.dvy.sod_targets, m.dvy.hyper, m.dvy.output_mean),
      dyaw_rate_(m.dyaw_rate.sod_inputs, m.dyaw_rate.sod_targets, m.dyaw_rate.hyper,
                 m.dyaw_rate.output_mean) {}

AccelerationOutput SodGpModel::evaluate(const AccelerationInput& input,
                                        AccelerationJacobian* jacobian) const {
  const Eigen::VectorXd x = input;
  Eigen::VectorXd g0, g1;
  const double dvy = dvy_.mean(x, jacobian ? &g0 : nullptr);
  const double dyaw_rate = dyaw_rate_.mean(x, jacobian ? &g1 : nullptr);
  return stackGpOutputs(dvy, dyaw_rate, g0, g1, jacobian);
}

AccelerationOutput SodGpModel::standardDeviation(const AccelerationInput& input,
                                                 AccelerationJacobian* jacobian) const {
  const Eigen::VectorXd x = input;
  Eigen::VectorXd g0, g1;
  const double dvy = dvy_.variance(x, jacobian ? &g0 : nullptr);
  const double dyaw_rate = dyaw_rate_.variance(x, jacobian ? &g1 : nullptr);
  return stackGpStandardDeviations(dvy, dyaw_rate, g0, g1, jacobian);
}

NearestNeighbourGpModel::NearestNeighbourGpModel(const GpModelFile& m)
    : dvy_(m.dvy.sod_inputs, m.dvy.sod_targets, m.dvy.hyper, m.dvy.output_mean, m.dvy.t_nn),
      dyaw_rate_(m.dyaw_rate.sod_inputs, m.dyaw_rate.sod_targets, m.dyaw_rate.hyper,
                 m.dyaw_rate.output_mean, m.dyaw_rate.t_nn) {}

AccelerationOutput NearestNeighbourGpModel::evaluate(const AccelerationInput& input,
                                                     AccelerationJacobian* jacobian) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Eigen::VectorXd x = input;
  Eigen::VectorXd g0, g1;
  const double dvy = dvy_.mean(x, dvy_workspace_, jacobian ? &g0 : nullptr);
  const double dyaw_rate = dyaw_rate_.mean(x, dyaw_rate_workspace_, jacobian ? &g1 : nullptr);
  return stackGpOutputs(dvy, dyaw_rate, g0, g1, jacobian);
}

AccelerationOutput NearestNeighbourGpModel::standardDeviation(
    const AccelerationInput& input, AccelerationJacobian* jacobian) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Eigen::VectorXd x = input;
  Eigen::VectorXd g0, g1;
  const double dvy = dvy_.variance(x, dvy_workspace_, jacobian ? &g0 : nullptr);
  const double dyaw_rate = dyaw_rate_.variance(x, dyaw_rate_workspace_, jacobian ? &g1 : nullptr);
  return stackGpStandardDeviations(dvy, dyaw_rate, g0, g1, jacobian);
}

}  // namespace kart
