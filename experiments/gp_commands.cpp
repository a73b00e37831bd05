// `kart train` and `kart gp predict`.

#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/csv.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "controller/gp_interval_models.h"
#include "experiments/commands.h"
#include "experiments/train.h"
#include "models/nominal_model.h"
#include "models/prior_plus_gp.h"

namespace kart::cli {
namespace {

struct TrainOptions {
  std::string data, validation, out, config, kart;
};

/// `kart train`'s output: the model's folder, written whole (model and reports together).
OutputDirectory trainOutput(const std::string& model) {
  const std::filesystem::path path(model);
  if (!path.has_filename()) throw InputError("--out", 0, "", model + " names a folder, not a file");
  try {
    return OutputDirectory(path.has_parent_path() ? path.parent_path().string() : ".",
                           OutputKind::kTrain);
  } catch (const InputError& e) {
    throw InputError(e.source(), e.line(), e.field(),
                     e.reason() + " (the model's folder is written whole, with its reports: " +
                         "give the model a folder of its own, e.g. gp/model.json)");
  }
}

void runTrain(const TrainOptions& options) {
  OutputDirectory out = trainOutput(options.out);
  experiments::TrainConfig config;
  if (!options.config.empty()) loadConfigFile(options.config, config);
  const KartParams params = options.kart.empty() ? KartParams{} : loadKartParams(options.kart);
  const experiments::GpData train = experiments::loadGpData(options.data);
  const experiments::GpData validation =
      experiments::loadGpData(options.validation.empty() ? options.data : options.validation);
  const experiments::TrainReport report =
      experiments::trainGpModel(train, validation, params, config);
  experiments::writeTrainOutputs(
      report,
      (std::filesystem::path(out.path()) / std::filesystem::path(options.out).filename()).string());
  out.commit();
  const std::string markdown = experiments::trainReportMarkdown(report);
  std::cout << markdown;
}

struct PredictOptions {
  std::string model, inputs, out, kart;
  GpMode mode = GpMode::kSubsetOfData;
};

void runPredict(const PredictOptions& options) {
  checkOutputFile(options.out, "--out");
  const GpModelFile file = loadGpModel(options.model);
  const KartParams params = options.kart.empty() ? KartParams{} : loadKartParams(options.kart);
  const NominalModel nominal(params);  // a grey-box file's prior
  const CsvTable table = readCsvFile(options.inputs);
  std::vector<std::vector<double>> columns;
  for (const char* name : kGpInputNames) columns.push_back(table.column(name));
  std::unique_ptr<AccelerationModel> gp;
  if (options.mode == GpMode::kSubsetOfData) {
    gp = std::make_unique<SodGpModel>(file);
  } else {
    gp = std::make_unique<NearestNeighbourGpModel>(file);
  }
  const PriorPlusGpModel model(gpPriorModel(file.prior, nominal), *gp);
  writeFileAtomically(options.out, [&](std::ostream& out) {
    out << "dvy_mean,dvy_std,dyaw_rate_mean,dyaw_rate_std\n";
    out.precision(10);
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
      AccelerationInput x;
      for (int i = 0; i < 6; ++i) x(i) = columns[i][r];
      const AccelerationOutput mean = model.evaluate(x);
      const AccelerationOutput std = model.standardDeviation(x);
      out << mean(0) << ',' << std(0) << ',' << mean(1) << ',' << std(1) << '\n';
    }
  });
  std::cout << "gp predict: " << table.rows.size() << " rows (" << enumName(options.mode) << ") -> "
            << options.out << "\n";
}

}  // namespace

void registerGpCommands(CLI::App& app) {
  auto train = std::make_shared<TrainOptions>();
  CLI::App* train_command = app.add_subcommand(
      "train",
      "train the GP model: MODEL.json, train_report.json and train_report.md beside it, "
      "in a folder of their own written whole");
  train_command->add_option("--data", train->data, "training data set (kart collect)")->required();
  train_command->add_option("--validation", train->validation,
                            "validation data set (default: the training set)");
  train_command->add_option("--out", train->out, "model file (kart-gp/1 JSON)")->required();
  train_command->add_option("--config", train->config, "train config YAML (docs/formats.md)");
  train_command->add_option("--kart", train->kart, "kart parameters of the nominal model");
  train_command->callback([train]() { runTrain(*train); });

  auto predict = std::make_shared<PredictOptions>();
  CLI::App* gp = app.add_subcommand("gp", "use a GP model");
  gp->require_subcommand(1);
  CLI::App* predict_command =
      gp->add_subcommand("predict", "posterior mean and std of both outputs for each input row");
  predict_command->add_option("--model", predict->model, "model file (kart-gp/1)")->required();
  predict_command->add_option("--inputs", predict->inputs, "CSV with the six input columns")
      ->required();
  predict_command->add_option("--out", predict->out, "output CSV")->required();
  predict_command->add_option("--kart", predict->kart,
                              "kart parameters of a grey-box model's nominal prior");
  addEnumOption(*predict_command, "--mode", predict->mode, "sod (whole SoD set) or nn (local GPs)");
  predict_command->callback([predict]() { runPredict(*predict); });
}

}  // namespace kart::cli
