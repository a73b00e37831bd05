#include "experiments/experiment.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/content_hash.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/learn.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;

bool sameMismatch(const sim::MismatchConfig& a, const sim::MismatchConfig& b) {
  return configToYaml(a) == configToYaml(b);
}

}  // namespace

ExperimentConfig withPlant(ExperimentConfig config) {
  config.collect.race.sim.mismatch = config.mismatch;
  config.race.sim.mismatch = config.mismatch;
  return config;
}

void validateExperimentConfig(const ExperimentConfig& config, const std::string& source) {
  checkRanges(config, source);
  if (config.track.empty()) throw InputError(source, 0, "track", "must name a track file");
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
    const LearningSettings& l = config.learning;
    const int laps = learningDataLaps(config);
    if (laps > l.data_lap_budget) {
      throw InputError(source, 0, "learning.data_lap_budget",
                       "collect_laps + learning.rounds x learning.round_laps + validation_laps = " +
                           std::to_string(laps) + " laps of data, more than the budget of " +
                           std::to_string(l.data_lap_budget));
    }
    withKeyPrefix("collect", [&] { validateCollectConfig(staged.collect, source); });
    RaceConfig race = staged.race;
    race.gp_model = "(trained)";
    withKeyPrefix("race", [&] { validateRaceConfig(race, source); });
  } else {
    if (config.validation_laps > 0) {
      throw InputError(source, 0, "validation_laps", "needs collect_laps > 0");
    }
    withKeyPrefix("race", [&] { validateRaceConfig(staged.race, source); });
  }
}

std::string experimentKey(const ExperimentConfig& config, FileKeyCache* cache) {
  FileKeyCache own;
  FileKeyCache& keys = cache != nullptr ? *cache : own;
  ExperimentConfig settings = config;
  settings.track.clear();  // files count by their contents, not their names
  settings.kart.clear();
  settings.race.gp_model.clear();
  return ContentHash()
      .add(configToYaml(settings))
      .add(keys(config.track))
      .add(keys(config.kart))
      .add(keys(config.race.gp_model))
      .hex();
}

namespace {

/// Copies the complete step `from` to the step `to` of the experiment `out`, whole, unless
/// `to` is already that step.
void copyStep(const fs::path& out, const fs::path& from, const fs::path& to, OutputKind kind) {
  std::ifstream key_file(from / kStepKeyFile);
  std::string key;
  key_file >> key;
  if (stepComplete(to, kind, key)) return;
  OutputDirectory step(to.string(), kind, OutputClaim{"--out", out});
  for (const fs::directory_entry& entry : fs::directory_iterator(from)) {
    const fs::path name = entry.path().filename();
    if (name == kOutputMarker || name == kStepKeyFile) continue;
    fs::copy(entry.path(), fs::path(step.path()) / name, fs::copy_options::recursive);
  }
  step.commitStep(key);
}

}  // namespace

void runExperiment(const ExperimentConfig& given, const std::string& source,
                   const std::string& out_dir) {
  validateExperimentConfig(given, source);
  const fs::path out(out_dir);
  claimResumableOutput(out, OutputKind::kExperiment);
  const auto begin = std::chrono::steady_clock::now();
  const ExperimentConfig config = withPlant(given);
  const std::string key = experimentKey(given);
  // Until it is written again, the directory does not look done.
  fs::remove(out / "result.json");
  std::cout << std::fixed << std::setprecision(2);

  if (config.collect_laps > 0) {
    // The learning rounds; the last round's model and race are the experiment's.
    const LearningOutcome learned =
        runLearning(given, source, (out / "learning").string(), {OutputClaim{"--out", out}, {}});
    const fs::path last =
        out / "learning" / ("round_" + std::to_string(learned.rounds.back().round));
    copyStep(out, last / "gp", out / "gp", OutputKind::kTrain);
    copyStep(out, last / "race", out / "race", OutputKind::kRace);
  } else {
    TrackLoadOptions load_options;
    load_options.allow_self_crossing = config.allow_self_crossing;
    const Track track = loadTrack(config.track, load_options);
    const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
    if (!stepComplete(out / "race", OutputKind::kRace, key)) {
      OutputDirectory step((out / "race").string(), OutputKind::kRace, OutputClaim{"--out", out});
      const RaceOutcome race = runRace(track, params, config.race, config.laps, step.path());
      step.commitStep(key);
      std::cout << "experiment: raced " << race.lap_times_s.size() << "/" << config.laps << " laps";
      for (const double lap : race.lap_times_s) std::cout << " " << lap << " s";
      std::cout << "; sim " << race.sim_status << std::endl;
    }
  }
  const double wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  writeFileAtomically((out / "result.json").string(), [&](std::ostream& file) {
    file << nlohmann::json{{"status", "ok"}, {"key", key}, {"wall_time_s", wall_time_s}}.dump(2)
         << '\n';
  });
}

}  // namespace kart::experiments
