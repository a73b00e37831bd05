#include "experiments/train.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/csv.h"
#include "common/input_error.h"
#include "common/interrupt.h"
#include "models/nominal_model.h"
#include "models/prior_plus_gp.h"

namespace kart::experiments {
namespace {

Eigen::VectorXd columnOf(const CsvTable& table, const std::string& name) {
  const std::vector<double> values = table.column(name);
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

bool hasColumn(const CsvTable& table, const std::string& name) {
  return std::find(table.columns.begin(), table.columns.end(), name) != table.columns.end();
}

/// RMSE of a model's outputs against targets.
OutputErrors errorsOf(const AccelerationModel& model, const Eigen::MatrixXd& inputs,
                      const Eigen::VectorXd& dvy, const Eigen::VectorXd& dyaw_rate) {
  double sum_dvy = 0.0, sum_dyaw = 0.0;
  for (Eigen::Index i = 0; i < inputs.rows(); ++i) {
    if (i % 256 == 0) throwIfInterrupted();
    const AccelerationOutput y = model.evaluate(inputs.row(i).transpose());
    sum_dvy += std::pow(y(0) - dvy(i), 2);
    sum_dyaw += std::pow(y(1) - dyaw_rate(i), 2);
  }
  const auto n = static_cast<double>(std::max<Eigen::Index>(1, inputs.rows()));
  return {std::sqrt(sum_dvy / n), std::sqrt(sum_dyaw / n)};
}

nlohmann::json errorsJson(const OutputErrors& e) {
  return {{"dvy", e.dvy}, {"dyaw_rate", e.dyaw_rate}};
}

nlohmann::json trainingJson(const GpTrainingResult& t) {
  return {{"lengthscales",
           std::vector<double>(t.hyper.lengthscales.data(),
                               t.hyper.lengthscales.data() + t.hyper.lengthscales.size())},
          {"signal_std", t.hyper.signal_std},
          {"noise_std", t.hyper.noise_std},
          {"output_mean", t.output_mean},
          {"log_likelihood", t.log_likelihood},
          {"iterations", t.iterations},
          {"seconds", t.seconds}};
}

}  // namespace

GpData loadGpData(const std::string& path) {
  const CsvTable table = readCsvFile(path);
  // Column `name` of the table, each value within `range` (else an input error at its line).
  const auto bounded = [&table](const std::string& name, const Range& range) {
    Eigen::VectorXd values = columnOf(table, name);
    for (Eigen::Index i = 0; i < values.size(); ++i) {
      if (!range.contains(values(i))) {
        throw InputError(table.source, table.lines[static_cast<std::size_t>(i)], name,
                         range.refusal(values(i)));
      }
    }
    return values;
  };
  GpData data;
  data.inputs.resize(static_cast<Eigen::Index>(table.rows.size()), 6);
  for (int i = 0; i < 6; ++i) data.inputs.col(i) = bounded(kGpInputNames[i], kGpInputRanges[i]);
  data.dvy = bounded("dvy", kGpTargetRange);
  data.dyaw_rate = bounded("dyaw_rate", kGpTargetRange);
  if (hasColumn(table, "true_dvy") && hasColumn(table, "true_dyaw_rate")) {
    data.true_dvy = bounded("true_dvy", kGpTargetRange);
    data.true_dyaw_rate = bounded("true_dyaw_rate", kGpTargetRange);
  }
  if (data.inputs.rows() < 2) throw InputError(path, 0, "", "needs at least two samples");
  return data;
}

GpData concatenateGpData(const std::vector<GpData>& sets) {
  Eigen::Index rows = 0;
  bool truth = !sets.empty();
  for (const GpData& set : sets) {
    rows += set.inputs.rows();
    truth = truth && set.true_dvy.size() == set.inputs.rows();
  }
  GpData out;
  out.inputs.resize(rows, 6);
  out.dvy.resize(rows);
  out.dyaw_rate.resize(rows);
  if (truth) {
    out.true_dvy.resize(rows);
    out.true_dyaw_rate.resize(rows);
  }
  Eigen::Index row = 0;
  for (const GpData& set : sets) {
    const Eigen::Index n = set.inputs.rows();
    out.inputs.middleRows(row, n) = set.inputs;
    out.dvy.segment(row, n) = set.dvy;
    out.dyaw_rate.segment(row, n) = set.dyaw_rate;
    if (truth) {
      out.true_dvy.segment(row, n) = set.true_dvy;
      out.true_dyaw_rate.segment(row, n) = set.true_dyaw_rate;
    }
    row += n;
  }
  return out;
}

GpData mirroredGpData(const GpData& data) {
  GpData image = data;
  for (const int input : {kInputVy, kInputYawRate, kInputSteer, kInputTv}) {
    image.inputs.col(input) *= -1.0;
  }
  for (Eigen::VectorXd* target :
       {&image.dvy, &image.dyaw_rate, &image.true_dvy, &image.true_dyaw_rate}) {
    *target *= -1.0;
  }
  return concatenateGpData({data, image});
}

TrainReport trainGpModel(const GpData& given, const GpData& validation, const KartParams& params,
                         const TrainConfig& config, const GpModelFile* hyperparameters) {
  checkRanges(config, "train config");
  const auto begin = std::chrono::steady_clock::now();
  const GpData train = config.mirror ? mirroredGpData(given) : given;
  const NominalModel nominal(params);
  const AccelerationModel* prior = gpPriorModel(config.prior, nominal);
  // The targets: the accelerations, or what the prior gets wrong of them.
  Eigen::VectorXd dvy = train.dvy, dyaw_rate = train.dyaw_rate;
  for (Eigen::Index i = 0; i < train.inputs.rows(); ++i) {
    const AccelerationOutput target = gpResidualTarget(prior, train.inputs.row(i).transpose(),
                                                       AccelerationOutput(dvy(i), dyaw_rate(i)));
    dvy(i) = target(0);
    dyaw_rate(i) = target(1);
  }
  TrainReport report;
  report.train_samples = static_cast<int>(given.inputs.rows());
  report.validation_samples = static_cast<int>(validation.inputs.rows());
  report.model.prior = config.prior;
  if (hyperparameters != nullptr && hyperparameters->prior != config.prior) {
    throw std::invalid_argument("GP training: hyperparameters of another prior");
  }
  report.model.dvy =
      fitGpOutputModel(train.inputs, dvy, config.training, config.sod_threshold, config.t_nn_dvy,
                       &report.dvy_training, hyperparameters ? &hyperparameters->dvy : nullptr);
  report.model.dyaw_rate = fitGpOutputModel(
      train.inputs, dyaw_rate, config.training, config.sod_threshold, config.t_nn_dyaw_rate,
      &report.dyaw_rate_training, hyperparameters ? &hyperparameters->dyaw_rate : nullptr);
  report.train_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  report.model.extra["training"] = {{"samples", report.train_samples},
                                    {"hyperparameters", hyperparameters ? "kept" : "fitted"},
                                    {"mirror", config.mirror},
                                    {"sod_threshold", config.sod_threshold},
                                    {"max_points", config.training.max_points},
                                    {"min_noise_std", config.training.min_noise_std}};

  const SodGpModel sod_gp(report.model);
  const NearestNeighbourGpModel nn_gp(report.model);
  const PriorPlusGpModel sod(prior, sod_gp), nn(prior, nn_gp);
  report.nominal = errorsOf(nominal, validation.inputs, validation.dvy, validation.dyaw_rate);
  report.sod = errorsOf(sod, validation.inputs, validation.dvy, validation.dyaw_rate);
  report.nn = errorsOf(nn, validation.inputs, validation.dvy, validation.dyaw_rate);
  report.has_truth = validation.true_dvy.size() == validation.inputs.rows();
  if (report.has_truth) {
    report.nominal_truth =
        errorsOf(nominal, validation.inputs, validation.true_dvy, validation.true_dyaw_rate);
    report.sod_truth =
        errorsOf(sod, validation.inputs, validation.true_dvy, validation.true_dyaw_rate);
    report.nn_truth =
        errorsOf(nn, validation.inputs, validation.true_dvy, validation.true_dyaw_rate);
  }
  return report;
}

nlohmann::json trainReportJson(const TrainReport& r) {
  nlohmann::json out = {
      {"rmse",
       {{"nominal", errorsJson(r.nominal)}, {"sod", errorsJson(r.sod)}, {"nn", errorsJson(r.nn)}}},
      {"sod_size",
       {{"dvy", r.model.dvy.sod_inputs.rows()},
        {"dyaw_rate", r.model.dyaw_rate.sod_inputs.rows()}}},
      {"t_nn", {{"dvy", r.model.dvy.t_nn}, {"dyaw_rate", r.model.dyaw_rate.t_nn}}},
      {"hyperparameters",
       {{"dvy", trainingJson(r.dvy_training)}, {"dyaw_rate", trainingJson(r.dyaw_rate_training)}}},
      {"prior", enumName(r.model.prior)},
      {"train_samples", r.train_samples},
      {"validation_samples", r.validation_samples},
      {"train_seconds", r.train_seconds}};
  if (r.has_truth) {
    out["rmse_against_truth"] = {{"nominal", errorsJson(r.nominal_truth)},
                                 {"sod", errorsJson(r.sod_truth)},
                                 {"nn", errorsJson(r.nn_truth)}};
  }
  return out;
}

std::string trainReportMarkdown(const TrainReport& r) {
  // The paper's simulation study, Tab. sim_comp_err (docs/method.md): nominal, SoD, NN.
  constexpr double kPaperDvy[] = {0.62, 0.44, 0.61};
  constexpr double kPaperDyawRate[] = {1.10, 0.73, 0.74};
  std::ostringstream md;
  md << std::fixed << std::setprecision(3);
  md << "| model | RMSE dvy/dt [m/s^2] | RMSE d yaw_rate/dt [rad/s^2] | paper dvy/dt | "
        "paper d yaw_rate/dt |\n|---|---|---|---|---|\n";
  const auto paper = [&](int row) {
    std::ostringstream cells;
    cells << std::fixed << std::setprecision(2) << kPaperDvy[row] << " | " << kPaperDyawRate[row];
    return cells.str();
  };
  md << "| nominal | " << r.nominal.dvy << " | " << r.nominal.dyaw_rate << " | " << paper(0)
     << " |\n";
  const std::string gp = r.model.prior == GpPrior::kNominal ? "nominal + GP" : "GP";
  md << "| " << gp << ", SoD (" << r.model.dvy.sod_inputs.rows() << " / "
     << r.model.dyaw_rate.sod_inputs.rows() << " points) | " << r.sod.dvy << " | "
     << r.sod.dyaw_rate << " | " << paper(1) << " |\n";
  md << "| " << gp << ", NN (T_NN " << r.model.dvy.t_nn << " / " << r.model.dyaw_rate.t_nn << ") | "
     << r.nn.dvy << " | " << r.nn.dyaw_rate << " | " << paper(2) << " |\n";
  md << "\nValidation on " << r.validation_samples << " samples; trained on " << r.train_samples
     << " in " << std::setprecision(1) << r.train_seconds << " s. The paper's columns are its "
     << "simulation study's (Tab. sim_comp_err, black-box GP).";
  if (r.has_truth) {
    md << std::setprecision(3) << " Against the simulator's true accelerations: nominal "
       << r.nominal_truth.dvy << " / " << r.nominal_truth.dyaw_rate << ", SoD " << r.sod_truth.dvy
       << " / " << r.sod_truth.dyaw_rate << ", NN " << r.nn_truth.dvy << " / "
       << r.nn_truth.dyaw_rate << ".";
  }
  md << "\n";
  return md.str();
}

void writeTrainOutputs(const TrainReport& report, const std::string& model_path) {
  const std::filesystem::path out(model_path);
  const std::filesystem::path directory = out.parent_path().empty() ? "." : out.parent_path();
  std::filesystem::create_directories(directory);
  saveGpModel(model_path, report.model);
  writeFileAtomically((directory / "train_report.json").string(),
                      [&](std::ostream& file) { file << trainReportJson(report).dump(2) << '\n'; });
  const std::string markdown = trainReportMarkdown(report);
  writeFileAtomically((directory / "train_report.md").string(),
                      [&](std::ostream& file) { file << markdown; });
}

}  // namespace kart::experiments
