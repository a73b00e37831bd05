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

/// The settings as the directory records them, without what may change between runs into
/// the same directory (the round count: more rounds extend the run).
std::string comparableSettings(ExperimentConfig config) {
  config.learning.rounds = 0;
  return configToYaml(config);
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

RoundResult readRoundJson(const std::string& path) {
  const nlohmann::json j = readJsonFile(path);
  RoundResult r;
  try {
    r.round = j.at("round").get<int>();
    r.driver = j.at("driver").get<std::string>();
    r.data_laps = j.at("data_laps").get<int>();
    r.collected_laps = j.at("collected_laps").get<int>();
    r.collect_violation_m = j.at("collect_violation_m").get<double>();
    r.samples = j.at("samples").get<int>();
    r.sod_dvy = j.at("sod_dvy").get<int>();
    r.sod_dyaw_rate = j.at("sod_dyaw_rate").get<int>();
    r.nn_rmse_dvy = j.at("nn_rmse_dvy").get<double>();
    r.nn_rmse_dyaw_rate = j.at("nn_rmse_dyaw_rate").get<double>();
    r.laps_completed = j.at("laps_completed").get<int>();
    r.laps_requested = j.at("laps_requested").get<int>();
    r.lap_times_s = j.at("lap_times_s").get<std::vector<double>>();
    r.flying_lap_s = j.at("flying_lap_s").get<double>();
    r.max_violation_m = j.at("max_violation_m").get<double>();
    r.safe_stop = j.at("safe_stop").get<bool>();
    r.solver_failures = j.at("solver_failures").get<int>();
    r.one_step_rmse_vy = j.at("one_step_rmse_vy").get<double>();
    r.one_step_rmse_yaw_rate = j.at("one_step_rmse_yaw_rate").get<double>();
    r.solve_ms_mean = j.at("solve_ms_mean").get<double>();
    r.solve_ms_max = j.at("solve_ms_max").get<double>();
    r.coverage = j.at("coverage").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, "", std::string("not a round record: ") + e.what());
  }
  return r;
}

/// The flying-lap mean of a race's laps (all but the first; the first if it is the only).
double flyingLap(const std::vector<double>& laps) {
  RunSummary summary;
  summary.lap_times_s = laps;
  return summary.flyingLapMean();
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

/// A race of `kind` on the experiment's plant into `dir`, or the one found complete there;
/// its flying lap.
double referenceLap(const Track& track, const KartParams& params, const ExperimentConfig& config,
                    ControllerKind kind, const fs::path& dir) {
  if (!fs::exists(dir / "summary.json")) {
    RaceConfig race = config.race;
    race.controller = kind;
    race.gp_model.clear();
    fs::remove_all(dir);
    runRace(track, params, race, config.laps, dir.string());
  }
  return loadRunSummary(dir.string()).flyingLapMean();
}

}  // namespace

int learningDataLaps(const ExperimentConfig& config) {
  return config.collect_laps + config.learning.rounds * config.learning.round_laps +
         config.validation_laps;
}

LearningOutcome runLearning(const ExperimentConfig& given, const std::string& source,
                            const std::string& out_dir) {
  if (given.collect_laps < 1) {
    throw InputError(source, 0, "collect_laps", "learning needs round 0's laps (at least 1)");
  }
  validateExperimentConfig(given, source);
  const ExperimentConfig config = withPlant(given);
  TrackLoadOptions load_options;
  load_options.allow_self_crossing = config.allow_self_crossing;
  const Track track = loadTrack(config.track, load_options);
  const KartParams params = config.kart.empty() ? KartParams{} : loadKartParams(config.kart);
  const fs::path out(out_dir);
  checkOutputDirectoryPath(out, "--out");
  fs::create_directories(out);

  // The directory's settings: a run into it must have the same (but for the round count).
  const fs::path settings_path = out / "learn.yaml";
  if (fs::exists(settings_path)) {
    ExperimentConfig recorded;
    loadConfigFile(settings_path.string(), recorded);
    if (comparableSettings(recorded) != comparableSettings(given)) {
      throw InputError(settings_path.string(), 0, "",
                       "the directory holds a learning run of other settings (only "
                       "learning.rounds may differ): use another directory, or remove it");
    }
  }
  writeFileAtomically(settings_path.string(),
                      [&](std::ostream& file) { file << configToYaml(given); });
  std::cout << std::fixed;

  std::optional<GpData> validation;
  if (config.validation_laps > 0) {
    const fs::path dir = out / "validation";
    if (!fs::exists(dir / "summary.json")) {
      fs::remove_all(dir);
      collectData(track, params, config.collect, config.validation_laps, config.validation_seed,
                  dir.string());
    }
    validation = loadGpData((dir / "dataset.csv").string());
  }

  LearningOutcome outcome;
  outcome.nominal_flying_lap_s =
      referenceLap(track, params, config, ControllerKind::kNominal, out / "references" / "nominal");
  outcome.informed_flying_lap_s = referenceLap(track, params, config, ControllerKind::kInformed,
                                               out / "references" / "informed");
  std::cout << "learn: references on this plant: nominal NMPC " << std::setprecision(2)
            << outcome.nominal_flying_lap_s << " s, informed NMPC " << outcome.informed_flying_lap_s
            << " s (flying laps)" << std::endl;

  std::vector<GpData> data;
  std::string model;    // the last round's
  bool redone = false;  // a round was run now: the later ones on disk are not its successors
  for (int k = 0; k <= config.learning.rounds; ++k) {
    const fs::path dir = out / ("round_" + std::to_string(k));
    const std::string model_path = (dir / "gp" / "model.json").string();
    if (!redone && fs::exists(dir / "round.json")) {  // complete: resumed
      outcome.rounds.push_back(readRoundJson((dir / "round.json").string()));
      data.push_back(loadGpData((dir / "data" / "dataset.csv").string()));
      model = model_path;
      std::cout << "learn: round " << k << " found complete" << std::endl;
      continue;
    }
    fs::remove_all(dir);  // a round that did not finish starts again
    redone = true;
    RoundResult r;
    r.round = k;
    r.driver = k == 0 ? "nominal" : "gp";
    r.data_laps = k == 0 ? config.collect_laps : config.learning.round_laps;
    const CollectConfig driver = k == 0 ? config.collect : explorationDriver(config, model);
    const CollectOutcome collected = collectData(track, params, driver, r.data_laps,
                                                 roundSeed(config, k), (dir / "data").string());
    r.collected_laps = collected.laps_completed;
    r.collect_violation_m = collected.max_track_violation_m;
    data.push_back(loadGpData((dir / "data" / "dataset.csv").string()));

    const GpData all = concatenateGpData(data);
    // Later rounds keep round 0's hyperparameters unless told to fit them again.
    std::optional<GpModelFile> first;
    if (k > 0 && !config.learning.refit_hyperparameters) {
      first = loadGpModel((out / "round_0" / "gp" / "model.json").string());
    }
    const TrainReport report = trainGpModel(all, validation ? *validation : all, params,
                                            config.train, first ? &*first : nullptr);
    writeTrainOutputs(report, model_path);
    model = model_path;
    r.samples = report.train_samples;
    r.sod_dvy = static_cast<int>(report.model.dvy.sod_inputs.rows());
    r.sod_dyaw_rate = static_cast<int>(report.model.dyaw_rate.sod_inputs.rows());
    r.nn_rmse_dvy = report.nn.dvy;
    r.nn_rmse_dyaw_rate = report.nn.dyaw_rate;

    RaceConfig race = config.race;
    race.gp_model = model_path;
    const RaceOutcome raced = runRace(track, params, race, config.laps, (dir / "race").string());
    const SolveTimeStatistics times = solveTimeStatistics(raced.log, race.nmpc.control_period_s);
    r.laps_completed = static_cast<int>(raced.lap_times_s.size());
    r.laps_requested = config.laps;
    r.lap_times_s = raced.lap_times_s;
    r.flying_lap_s = flyingLap(raced.lap_times_s);
    r.max_violation_m = raced.max_track_violation_m;
    r.safe_stop = raced.safe_stop;
    r.solver_failures = raced.solver_failures;
    r.one_step_rmse_vy = raced.one_step_rmse(0);
    r.one_step_rmse_yaw_rate = raced.one_step_rmse(1);
    r.solve_ms_mean = times.mean;
    r.solve_ms_max = times.max;
    r.coverage = raced.coverage;
    writeFileAtomically((dir / "round.json").string(),
                        [&](std::ostream& file) { file << roundJson(r).dump(2) << '\n'; });
    std::cout << "learn: round " << k << " (" << r.driver << " driver): " << r.collected_laps << "/"
              << r.data_laps << " laps collected, " << r.samples << " samples, SoD " << r.sod_dvy
              << "/" << r.sod_dyaw_rate << "; raced " << r.laps_completed << "/" << r.laps_requested
              << " laps, flying lap " << std::setprecision(2) << r.flying_lap_s << " s ("
              << ratio(r.flying_lap_s, outcome.nominal_flying_lap_s) << " x nominal, "
              << ratio(r.flying_lap_s, outcome.informed_flying_lap_s) << " x informed), violation "
              << std::setprecision(3) << r.max_violation_m << " m, coverage " << r.coverage
              << std::endl;
    outcome.rounds.push_back(r);
  }
  writeRoundsTable(outcome, out);
  // The final model: the last round's, with its train report.
  const fs::path last = fs::path(model).parent_path();
  outcome.final_model = (out / "model.json").string();
  for (const char* file : {"model.json", "train_report.json", "train_report.md"}) {
    copyFileAtomically((last / file).string(), (out / file).string());
  }
  return outcome;
}

}  // namespace kart::experiments
