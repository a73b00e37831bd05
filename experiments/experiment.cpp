#include "experiments/experiment.h"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"

namespace kart::experiments {
namespace {

bool sameMismatch(const sim::MismatchConfig& a, const sim::MismatchConfig& b) {
  return configToYaml(a) == configToYaml(b);
}

/// The experiment's stages with the one plant set in each.
ExperimentConfig withPlant(ExperimentConfig config) {
  config.collect.race.sim.mismatch = config.mismatch;
  config.race.sim.mismatch = config.mismatch;
  return config;
}

}  // namespace

void validateExperimentConfig(const ExperimentConfig& config, const std::string& source) {
  if (config.track.empty()) throw InputError(source, 0, "track", "must name a track file");
  requirePositive(config.laps, source, "laps");
  requireNonNegative(config.collect_laps, source, "collect_laps");
  requireNonNegative(config.validation_laps, source, "validation_laps");
  requireNonNegative(config.collect_seed, source, "collect_seed");
  requireNonNegative(config.validation_seed, source, "validation_seed");
  const sim::MismatchConfig stage_default;
  for (const auto& [field, stage] :
       {std::pair{"race.sim.mismatch", &config.race.sim.mismatch},
        std::pair{"collect.race.sim.mismatch", &config.collect.race.sim.mismatch}}) {
    if (!sameMismatch(*stage, stage_default)) {
      throw InputError(source, 0, field,
                       "set the plant under `mismatch:`: it is the same plant in every stage");
    }
  }
  const ExperimentConfig staged = withPlant(config);
  if (config.collect_laps > 0) {
    if (config.race.controller != ControllerKind::kGp) {
      throw InputError(source, 0, "race.controller",
                       "must be gp when collect_laps > 0: the race uses the model trained here");
    }
    if (!config.race.gp_model.empty()) {
      throw InputError(source, 0, "race.gp_model",
                       "must be empty when collect_laps > 0: the race uses the model trained here");
    }
    if (config.train.prior != "zero" && config.train.prior != "nominal") {
      throw InputError(source, 0, "train.prior", "must be zero or nominal");
    }
    validateRaceConfig(staged.collect.race, source + " (collect.race)");
    RaceConfig race = staged.race;
    race.gp_model = "(trained)";
    validateRaceConfig(race, source + " (race)");
  } else {
    if (config.validation_laps > 0) {
      throw InputError(source, 0, "validation_laps", "needs collect_laps > 0");
    }
    validateRaceConfig(staged.race, source + " (race)");
  }
}

void runExperiment(const ExperimentConfig& given, const std::string& source,
                   const std::string& out_dir) {
  validateExperimentConfig(given, source);
  const auto begin = std::chrono::steady_clock::now();
  ExperimentConfig config = withPlant(given);
  TrackLoadOptions load_options;
  load_options.allow_self_crossing = config.allow_self_crossing;
  const Track track = loadTrack(config.track, load_options);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
  const std::filesystem::path out(out_dir);
  std::filesystem::create_directories(out);
  std::cout << std::fixed << std::setprecision(2);

  if (config.collect_laps > 0) {
    const std::string train_dir = (out / "data_train").string();
    const CollectOutcome train_data = collectData(
        track, params, config.collect, config.collect_laps, config.collect_seed, train_dir);
    std::cout << "experiment: collected " << train_data.samples.size() << " samples in "
              << train_data.race.lap_times_s.size() << "/" << config.collect_laps << " laps"
              << std::endl;
    std::string validation_path = train_dir + "/dataset.csv";
    if (config.validation_laps > 0) {
      const std::string validation_dir = (out / "data_validation").string();
      const CollectOutcome validation =
          collectData(track, params, config.collect, config.validation_laps, config.validation_seed,
                      validation_dir);
      std::cout << "experiment: collected " << validation.samples.size() << " validation samples"
                << std::endl;
      validation_path = validation_dir + "/dataset.csv";
    }
    const TrainReport report = trainGpModel(loadGpData(train_dir + "/dataset.csv"),
                                            loadGpData(validation_path), params, config.train);
    const std::string model_path = (out / "gp" / "model.json").string();
    writeTrainOutputs(report, model_path);
    std::cout << "experiment: trained the GP, validation RMSE (NN) dvy " << std::setprecision(3)
              << report.nn.dvy << " m/s^2, dyaw_rate " << report.nn.dyaw_rate << " rad/s^2"
              << std::endl;
    config.race.gp_model = model_path;
  }

  const RaceOutcome race =
      runRace(track, params, config.race, config.laps, (out / "race").string());
  std::cout << "experiment: raced " << race.lap_times_s.size() << "/" << config.laps << " laps";
  for (const double lap : race.lap_times_s) std::cout << " " << std::setprecision(2) << lap << " s";
  std::cout << "; sim " << race.sim_status << std::endl;

  const double wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  writeFileAtomically((out / "result.json").string(), [&](std::ostream& file) {
    file << nlohmann::json{{"status", "ok"}, {"wall_time_s", wall_time_s}}.dump(2) << '\n';
  });
}

}  // namespace kart::experiments
