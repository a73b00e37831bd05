#include "experiments/learn.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/content_hash.h"
#include "common/input_error.h"
#include "common/json_file.h"
#include "common/output_directory.h"
#include "experiments/compare.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;

/// Round k's data seed: round 0 has the experiment's, later rounds their own.
int roundSeed(const ExperimentConfig& config, int round) {
  return config.collect_seed + 1000 * round;
}

/// The exploring LbNMPC on `model` as a collecting driver: the race's controller with the
/// collection's plant, sensors and patience, its caution relaxed, its speed cap past the
/// data, its commands perturbed, its line and terminal weights varied (but not the grip its
/// nominal model believes in: a grey box's prior is the model it was trained against).
CollectConfig explorationDriver(const ExperimentConfig& config, const std::string& model) {
  const ExplorationSettings& e = config.learning.explore;
  CollectConfig out = config.collect;
  out.race = config.race;
  out.race.sim = config.collect.race.sim;
  out.race.nmpc.max_consecutive_failures = config.collect.race.nmpc.max_consecutive_failures;
  out.race.controller = ControllerKind::kGp;
  out.race.gp_model = model;
  out.race.gp.cautious = e.cautious;
  out.race.gp.speed_margin_m_per_s = e.speed_margin_m_per_s;
  out.perturbation = e.perturbation;
  out.randomisation.grip_scale_min = out.randomisation.grip_scale_max =
      config.race.model_grip_scale;
  out.randomisation.line_offset_max_m = e.line_offset_max_m;
  out.randomisation.weight_decades = e.weight_decades;
  return out;
}

nlohmann::json roundJson(const RoundResult& r) {
  return {{"round", r.round},
          {"driver", r.driver},
          {"data_laps", r.data_laps},
          {"collected_laps", r.collected_laps},
          {"collect_violation_m", r.collect_violation_m},
          {"samples", r.samples},
          {"sod_dvy", r.sod_dvy},
          {"sod_dyaw_rate", r.sod_dyaw_rate},
          {"nn_rmse_dvy", r.nn_rmse_dvy},
          {"nn_rmse_dyaw_rate", r.nn_rmse_dyaw_rate},
          {"laps_completed", r.laps_completed},
          {"laps_requested", r.laps_requested},
          {"lap_times_s", r.lap_times_s},
          {"flying_lap_s", r.flying_lap_s},
          {"max_violation_m", r.max_violation_m},
          {"safe_stop", r.safe_stop},
          {"solver_failures", r.solver_failures},
          {"one_step_rmse_vy", r.one_step_rmse_vy},
          {"one_step_rmse_yaw_rate", r.one_step_rmse_yaw_rate},
          {"solve_ms_mean", r.solve_ms_mean},
          {"solve_ms_max", r.solve_ms_max},
          {"coverage", r.coverage}};
}

/// A round's figures, read from its three complete steps' own records.
RoundResult roundFromSteps(int round, const fs::path& dir) {
  RoundResult r;
  r.round = round;
  r.driver = round == 0 ? "nominal" : "gp";
  const std::string collected = (dir / "data" / "summary.json").string();
  const std::string trained = (dir / "gp" / "train_report.json").string();
  const std::string raced = (dir / "race" / "summary.json").string();
  std::string reading = collected;
  try {
    const nlohmann::json c = readJsonFile(collected);
    r.data_laps = c.at("laps_requested").get<int>();
    r.collected_laps = c.at("laps_completed").get<int>();
    r.collect_violation_m = c.at("max_track_violation_m").get<double>();
    reading = trained;
    const nlohmann::json t = readJsonFile(trained);
    r.samples = t.at("train_samples").get<int>();
    r.sod_dvy = t.at("sod_size").at("dvy").get<int>();
    r.sod_dyaw_rate = t.at("sod_size").at("dyaw_rate").get<int>();
    r.nn_rmse_dvy = t.at("rmse").at("nn").at("dvy").get<double>();
    r.nn_rmse_dyaw_rate = t.at("rmse").at("nn").at("dyaw_rate").get<double>();
    reading = raced;
    const nlohmann::json race = readJsonFile(raced);
    r.laps_requested = race.at("laps_requested").get<int>();
    r.lap_times_s = race.at("lap_times_s").get<std::vector<double>>();
    r.laps_completed = static_cast<int>(r.lap_times_s.size());
    r.max_violation_m = race.at("max_track_violation_m").get<double>();
    r.safe_stop = race.at("safe_stop").get<bool>();
    r.solver_failures = race.at("solver_failures").get<int>();
    r.one_step_rmse_vy = race.at("one_step_rmse").at("vy").get<double>();
    r.one_step_rmse_yaw_rate = race.at("one_step_rmse").at("yaw_rate").get<double>();
    r.solve_ms_mean = race.at("solve_ms").at("mean").get<double>();
    r.solve_ms_max = race.at("solve_ms").at("max").get<double>();
    r.coverage = race.at("coverage").at("share").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(reading, 0, "", std::string("not a complete step's record: ") + e.what());
  }
  RunSummary summary;
  summary.lap_times_s = r.lap_times_s;
  r.flying_lap_s = summary.flyingLapMean();
  return r;
}

/// A ratio for the table ("-" without a reference or a lap).
std::string ratio(double lap, double reference) {
  if (!(lap > 0.0) || !(reference > 0.0)) return "-";
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << lap / reference;
  return out.str();
}

void writeRoundsTable(const LearningOutcome& o, const fs::path& out) {
  writeFileAtomically((out / "rounds.csv").string(), [&](std::ostream& file) {
    file << "round,driver,data_laps,collected_laps,collect_violation_m,samples,sod_dvy,"
            "sod_dyaw_rate,nn_rmse_dvy,nn_rmse_dyaw_rate,laps_completed,laps_requested,"
            "flying_lap_s,lap_ratio_nominal,lap_ratio_informed,max_violation_m,safe_stop,"
            "solver_failures,one_step_rmse_vy,one_step_rmse_yaw_rate,solve_ms_mean,"
            "solve_ms_max,coverage,nominal_flying_lap_s,informed_flying_lap_s\n";
    file << std::setprecision(6);
    for (const RoundResult& r : o.rounds) {
      file << r.round << ',' << r.driver << ',' << r.data_laps << ',' << r.collected_laps << ','
           << r.collect_violation_m << ',' << r.samples << ',' << r.sod_dvy << ','
           << r.sod_dyaw_rate << ',' << r.nn_rmse_dvy << ',' << r.nn_rmse_dyaw_rate << ','
           << r.laps_completed << ',' << r.laps_requested << ',' << r.flying_lap_s << ','
           << ratio(r.flying_lap_s, o.nominal_flying_lap_s) << ','
           << ratio(r.flying_lap_s, o.informed_flying_lap_s) << ',' << r.max_violation_m << ','
           << (r.safe_stop ? 1 : 0) << ',' << r.solver_failures << ',' << r.one_step_rmse_vy << ','
           << r.one_step_rmse_yaw_rate << ',' << r.solve_ms_mean << ',' << r.solve_ms_max << ','
           << r.coverage << ',' << o.nominal_flying_lap_s << ',' << o.informed_flying_lap_s << '\n';
    }
  });
  writeFileAtomically((out / "rounds.md").string(), [&](std::ostream& file) {
    file << std::fixed;
    file << "| round | driver | data laps | samples | SoD dvy / yaw | laps | flying lap [s] | "
            "/ nominal | / informed | max violation [m] | one-step RMSE vy / yaw rate | "
            "solve mean / max [ms] | coverage |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const RoundResult& r : o.rounds) {
      file << "| " << r.round << " | " << r.driver << " | " << r.collected_laps << "/"
           << r.data_laps << " | " << r.samples << " | " << r.sod_dvy << " / " << r.sod_dyaw_rate
           << " | " << r.laps_completed << "/" << r.laps_requested
           << (r.safe_stop ? " (safe stop)" : "") << " | " << std::setprecision(2) << r.flying_lap_s
           << " | " << ratio(r.flying_lap_s, o.nominal_flying_lap_s) << " | "
           << ratio(r.flying_lap_s, o.informed_flying_lap_s) << " | " << std::setprecision(3)
           << r.max_violation_m << " | " << std::setprecision(4) << r.one_step_rmse_vy << " / "
           << r.one_step_rmse_yaw_rate << " | " << std::setprecision(2) << r.solve_ms_mean << " / "
           << r.solve_ms_max << " | " << std::setprecision(3) << r.coverage << " |\n";
    }
    file << "\nThe nominal NMPC's flying lap on the same plant: " << std::setprecision(2)
         << o.nominal_flying_lap_s << " s; the informed NMPC's (the nominal model given the "
         << "plant's parameters): " << o.informed_flying_lap_s << " s.\n";
  });
}

/// The inputs every step of a learning run depends on: the settings (but for the round
/// count) and the contents of the files they name, however the paths are spelt.
struct RunKeys {
  std::string settings, track, kart;

  std::string all() const { return ContentHash().add(settings).add(track).add(kart).hex(); }
  nlohmann::json json() const { return {{"settings", settings}, {"track", track}, {"kart", kart}}; }
};

RunKeys runKeys(const ExperimentConfig& given) {
  ExperimentConfig settings = given;
  settings.learning.rounds = 0;  // more rounds extend a run
  settings.track.clear();        // files count by their contents, not their names
  settings.kart.clear();
  return {ContentHash().add(configToYaml(settings)).hex(), fileContentKey(given.track),
          fileContentKey(given.kart)};
}

/// Records the run's keys in DIR/learn.json (and its settings in learn.yaml), or throws if
/// DIR holds a run of other settings or other input files.
void claimLearningRun(const fs::path& out, const ExperimentConfig& given, const RunKeys& keys) {
  const fs::path record = out / "learn.json";
  if (fs::exists(record)) {
    const nlohmann::json recorded = readJsonFile(record.string());
    for (const auto& [part, what] :
         {std::pair{"settings", "settings (only learning.rounds may differ)"},
          std::pair{"track", "track file's contents"}, std::pair{"kart", "kart file's contents"}}) {
      if (!recorded.contains(part) || recorded[part] != keys.json()[part]) {
        throw InputError(out.string(), 0, "",
                         std::string("holds a learning run of other ") + what +
                             ": use another directory, or remove it");
      }
    }
  }
  writeFileAtomically((out / "learn.yaml").string(),
                      [&](std::ostream& file) { file << configToYaml(given); });
  writeFileAtomically(record.string(),
                      [&](std::ostream& file) { file << keys.json().dump(2) << '\n'; });
}

/// Runs `make(directory)` as the step `dir` of the learning run `run` unless it is complete
/// with `key`; whole or not at all. Returns whether it ran.
template <class Make>
bool runStep(const fs::path& run, const fs::path& dir, OutputKind kind, const std::string& key,
             Make&& make) {
  if (stepComplete(dir, kind, key)) return false;
  OutputDirectory step(dir.string(), kind, OutputClaim{"--out", run});
  make(step.path());
  step.commitStep(key);
  return true;
}

/// A race of `kind` on the experiment's plant as the step `dir`; its flying lap.
double referenceLap(const Track& track, const KartParams& params, const ExperimentConfig& config,
                    ControllerKind kind, const fs::path& run, const fs::path& dir,
                    const std::string& key) {
  runStep(run, dir, OutputKind::kRace, key, [&](const std::string& into) {
    RaceConfig race = config.race;
    race.controller = kind;
    race.gp_model.clear();
    runRace(track, params, race, config.laps, into);
  });
  return loadRunSummary(dir.string()).flyingLapMean();
}

/// The path of round `k`'s step `step` ("data", "gp", "race") in the run `out`.
fs::path roundStep(const fs::path& out, int k, const char* step) {
  return out / ("round_" + std::to_string(k)) / step;
}

/// The three steps of round `k` (collect, train, race) into DIR/round_K, each skipped where
/// it is complete with the key of its inputs: the run's, and the contents of the files it
/// reads (the model that drives, the data sets it trains on, the model it races). The
/// round's figures from their records.
RoundResult runRound(const Track& track, const KartParams& params, const ExperimentConfig& config,
                     const fs::path& out, const std::string& run_key, int k,
                     const std::optional<std::string>& validation_path) {
  const fs::path dir = out / ("round_" + std::to_string(k));
  const std::string previous = (roundStep(out, k - 1, "gp") / "model.json").string();
  fs::create_directories(dir);
  const std::string round = "round " + std::to_string(k);
  std::vector<std::string> found;
  const std::string data_key = ContentHash()
                                   .add(run_key)
                                   .add(round + " data")
                                   .add(k > 0 ? fileContentKey(previous) : "")
                                   .hex();
  if (!runStep(out, dir / "data", OutputKind::kCollect, data_key, [&](const std::string& into) {
        const CollectConfig driver = k == 0 ? config.collect : explorationDriver(config, previous);
        const int laps = k == 0 ? config.collect_laps : config.learning.round_laps;
        collectData(track, params, driver, laps, roundSeed(config, k), into);
      })) {
    found.emplace_back("data");
  }

  const std::string first = (roundStep(out, 0, "gp") / "model.json").string();
  const bool keep_first = k > 0 && !config.learning.refit_hyperparameters;
  std::vector<std::string> data_paths;
  for (int i = 0; i <= k; ++i)
    data_paths.push_back((roundStep(out, i, "data") / "dataset.csv").string());
  ContentHash gp_key;
  gp_key.add(run_key).add(round + " gp").add(keep_first ? fileContentKey(first) : "");
  gp_key.add(validation_path ? fileContentKey(*validation_path) : "");
  for (const std::string& path : data_paths) gp_key.addFile(path);
  if (!runStep(out, dir / "gp", OutputKind::kTrain, gp_key.hex(), [&](const std::string& into) {
        std::vector<GpData> data;
        for (const std::string& path : data_paths) data.push_back(loadGpData(path));
        const GpData all = concatenateGpData(data);
        const std::optional<GpData> validation =
            validation_path ? std::optional<GpData>(loadGpData(*validation_path)) : std::nullopt;
        // Later rounds keep round 0's hyperparameters unless told to fit them again.
        std::optional<GpModelFile> kept;
        if (keep_first) kept = loadGpModel(first);
        const TrainReport report = trainGpModel(all, validation ? *validation : all, params,
                                                config.train, kept ? &*kept : nullptr);
        writeTrainOutputs(report, (fs::path(into) / "model.json").string());
      })) {
    found.emplace_back("gp");
  }

  const std::string model = (dir / "gp" / "model.json").string();
  const std::string race_key =
      ContentHash().add(run_key).add(round + " race").add(fileContentKey(model)).hex();
  if (!runStep(out, dir / "race", OutputKind::kRace, race_key, [&](const std::string& into) {
        RaceConfig race = config.race;
        race.gp_model = model;
        runRace(track, params, race, config.laps, into);
      })) {
    found.emplace_back("race");
  }
  RoundResult r = roundFromSteps(k, dir);
  writeFileAtomically((dir / "round.json").string(),
                      [&](std::ostream& file) { file << roundJson(r).dump(2) << '\n'; });
  if (found.size() == 3) {
    std::cout << "learn: round " << k << " found complete" << std::endl;
  } else {
    for (const std::string& step : found) {
      std::cout << "learn: round " << k << ": " << step << " found complete" << std::endl;
    }
  }
  return r;
}

void printRound(const RoundResult& r, const LearningOutcome& outcome) {
  std::cout << "learn: round " << r.round << " (" << r.driver << " driver): " << r.collected_laps
            << "/" << r.data_laps << " laps collected, " << r.samples << " samples, SoD "
            << r.sod_dvy << "/" << r.sod_dyaw_rate << "; raced " << r.laps_completed << "/"
            << r.laps_requested << " laps, flying lap " << std::setprecision(2) << r.flying_lap_s
            << " s (" << ratio(r.flying_lap_s, outcome.nominal_flying_lap_s) << " x nominal, "
            << ratio(r.flying_lap_s, outcome.informed_flying_lap_s) << " x informed), violation "
            << std::setprecision(3) << r.max_violation_m << " m, coverage " << r.coverage
            << std::endl;
}

}  // namespace

int learningDataLaps(const ExperimentConfig& config) {
  return config.collect_laps + config.learning.rounds * config.learning.round_laps +
         config.validation_laps;
}

LearningOutcome runLearning(const ExperimentConfig& given, const std::string& source,
                            const std::string& out_dir, const LearningOptions& options) {
  if (given.collect_laps < 1) {
    throw InputError(source, 0, "collect_laps", "learning needs round 0's laps (at least 1)");
  }
  validateExperimentConfig(given, source);
  const fs::path out(out_dir);
  claimResumableOutput(out, OutputKind::kLearn, options.claim);
  const ExperimentConfig config = withPlant(given);
  TrackLoadOptions load_options;
  load_options.allow_self_crossing = config.allow_self_crossing;
  const Track track = loadTrack(config.track, load_options);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
  const RunKeys keys = runKeys(given);
  claimLearningRun(out, given, keys);
  const std::string run_key = keys.all();
  std::cout << std::fixed;

  std::optional<std::string> validation;
  if (config.validation_laps > 0) {
    const fs::path dir = out / "validation";
    runStep(out, dir, OutputKind::kCollect, ContentHash().add(run_key).add("validation").hex(),
            [&](const std::string& into) {
              collectData(track, params, config.collect, config.validation_laps,
                          config.validation_seed, into);
            });
    validation = (dir / "dataset.csv").string();
  }

  LearningOutcome outcome;
  for (const auto& [kind, name] : {std::pair{ControllerKind::kNominal, "nominal"},
                                   std::pair{ControllerKind::kInformed, "informed"}}) {
    const double lap =
        referenceLap(track, params, config, kind, out, out / "references" / name,
                     ContentHash().add(run_key).add(std::string("reference ") + name).hex());
    (kind == ControllerKind::kNominal ? outcome.nominal_flying_lap_s
                                      : outcome.informed_flying_lap_s) = lap;
  }
  std::cout << "learn: references on this plant: nominal NMPC " << std::setprecision(2)
            << outcome.nominal_flying_lap_s << " s, informed NMPC " << outcome.informed_flying_lap_s
            << " s (flying laps)" << std::endl;

  for (int k = 0; k <= config.learning.rounds; ++k) {
    outcome.rounds.push_back(runRound(track, params, config, out, run_key, k, validation));
    printRound(outcome.rounds.back(), outcome);
  }

  // The result, whole: the tables, the final model (the last round's) with its report.
  ResultSet result(out, OutputKind::kLearn);
  writeRoundsTable(outcome, result.path());
  const fs::path last = out / ("round_" + std::to_string(config.learning.rounds)) / "gp";
  for (const char* file : {"model.json", "train_report.json", "train_report.md"}) {
    copyFileAtomically((last / file).string(), (fs::path(result.path()) / file).string());
  }
  if (options.finish) options.finish(result.path());
  result.commit();
  outcome.final_model = (out / "model.json").string();
  return outcome;
}

}  // namespace kart::experiments
