// `kart race`: the NMPC racing laps in the simulator.

#include <charconv>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "common/config.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/commands.h"
#include "experiments/race.h"

namespace kart::cli {
namespace {

struct RaceOptions {
  std::string track;
  ControllerKind controller = ControllerKind::kNominal;  ///< if given: overrides the config's
  CLI::Option* controller_option = nullptr;
  OcpSolverKind solver = OcpSolverKind::kRti;  ///< if given: overrides the config's
  CLI::Option* solver_option = nullptr;
  std::string gp;
  GpMode gp_mode = GpMode::kNearestNeighbour;  ///< if given: overrides the config's
  CLI::Option* gp_mode_option = nullptr;
  int laps = 3;
  std::string out;
  std::string config;
  std::string kart;
  std::string mismatch;
  int seed = -1;
  bool adapt = false;
  std::string latency;     ///< zero, measured or seconds; empty: the config's
  double cpu_scale = 0.0;  ///< 0: the config's
  bool allow_self_crossing = false;
};

/// `--latency SECONDS`: a finite number >= 0 of seconds, or an InputError.
double latencySeconds(const std::string& word) {
  double seconds = 0.0;
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), seconds);
  if (error != std::errc() || end != word.data() + word.size() || !std::isfinite(seconds) ||
      seconds < 0.0) {
    throw InputError("--latency", 0, "",
                     "must be zero, measured or a number of seconds >= 0, not '" + word + "'");
  }
  return seconds;
}

void runRaceCommand(const RaceOptions& options) {
  OutputDirectory out(options.out, OutputKind::kRace);
  TrackLoadOptions load_options;
  load_options.allow_self_crossing = options.allow_self_crossing;
  const Track track = loadTrack(options.track, load_options);
  const KartParams params = options.kart.empty() ? KartParams{} : loadKartParams(options.kart);
  experiments::RaceConfig config;
  if (!options.config.empty()) loadConfigFile(options.config, config);
  if (!options.mismatch.empty()) loadConfigFile(options.mismatch, config.sim.mismatch);
  // The command line overrides the config file.
  if (options.controller_option->count() > 0) config.controller = options.controller;
  if (!options.gp.empty()) config.gp_model = options.gp;
  if (options.gp_mode_option->count() > 0) config.gp.mode = options.gp_mode;
  if (options.solver_option->count() > 0) config.solver = options.solver;
  if (options.seed >= 0) config.sim.sensors.seed = options.seed;
  if (options.adapt) config.gp.online.enabled = true;
  if (!options.latency.empty()) {
    if (const std::optional<experiments::LatencyMode> mode =
            parseEnum<experiments::LatencyMode>(options.latency);
        mode && *mode != experiments::LatencyMode::kFixed) {
      config.latency.mode = *mode;
    } else {
      config.latency.mode = experiments::LatencyMode::kFixed;
      config.latency.seconds = latencySeconds(options.latency);
    }
  }
  if (options.cpu_scale > 0.0) config.latency.cpu_scale = options.cpu_scale;
  const std::string source = options.config.empty() ? "race options" : options.config;
  experiments::validateRaceConfig(config, source);
  const experiments::RaceOutcome outcome =
      experiments::runRace(track, params, config, options.laps, out.path(), {}, source);
  out.commit();
  std::cout << std::fixed << std::setprecision(2) << "race: " << track.name() << ", "
            << enumName(config.controller) << ", " << enumName(config.solver) << ", "
            << outcome.lap_times_s.size() << "/" << options.laps << " laps";
  for (const double lap : outcome.lap_times_s) std::cout << " " << lap << " s";
  std::cout << "; sim " << outcome.sim_status << (outcome.safe_stop ? ", safe stop" : "")
            << "; max track violation " << std::setprecision(3) << outcome.max_track_violation_m
            << " m; solver failures " << outcome.solver_failures << "; " << std::setprecision(1)
            << outcome.wall_time_s << " s wall;";
  if (config.latency.mode != experiments::LatencyMode::kZero) {
    std::cout << " latency " << enumName(config.latency.mode) << ", skipped ticks "
              << outcome.skipped_ticks << ";";
  }
  std::cout << " one-step RMSE vy " << std::setprecision(4) << outcome.one_step_rmse(0)
            << " m/s, yaw rate " << outcome.one_step_rmse(1) << " rad/s";
  if (outcome.online) {
    std::cout << "; online points added " << outcome.online->points_added << ", forgotten "
              << outcome.online->points_forgotten << ", discounted "
              << outcome.online->points_discounted << "; rear grip share " << std::setprecision(3)
              << outcome.online->rear_grip_share;
  }
  std::cout << '\n';
}

}  // namespace

void registerRaceCommands(CLI::App& app) {
  auto options = std::make_shared<RaceOptions>();
  CLI::App* command = app.add_subcommand(
      "race", "race laps with the NMPC in the simulator: DIR/log.csv, DIR/summary.json");
  command->add_option("--track", options->track, "track file")->required();
  options->controller_option = addEnumOption(
      *command, "--controller", options->controller,
      "prediction model: nominal (physics), gp (the LbNMPC; needs --gp) or informed (physics "
      "given the plant's parameters: --mismatch applied to the model too)");
  command->add_option("--gp", options->gp, "GP model file (kart train --out) of --controller gp");
  options->gp_mode_option =
      addEnumOption(*command, "--gp-mode", options->gp_mode,
                    "nn: local GPs per shooting node (the paper's); sod: the SoD GP everywhere");
  options->solver_option =
      addEnumOption(*command, "--solver", options->solver,
                    "rti (real-time iteration on the structured QP solver; the default) or ipopt");
  addNumberOption(*command, "--laps", options->laps, "laps to race", kLapsRange);
  command->add_option("--out", options->out, "output directory")->required();
  command->add_option("--config", options->config,
                      "race config YAML: nmpc, ocp, solver, ipopt, rti, sim, raceline "
                      "(docs/formats.md)");
  command->add_option("--kart", options->kart, "kart parameter YAML (default models/kart.yaml)");
  command->add_option("--mismatch", options->mismatch,
                      "YAML of how the plant differs from the model (configs/mismatch_*.yaml)");
  addNumberOption(*command, "--seed", options->seed, "sensor noise seed (overrides the config)",
                  kSeedRange);
  command->add_flag("--adapt", options->adapt,
                    "the LbNMPC's GPs learn while it drives (gp.online.enabled)");
  command->add_option("--latency", options->latency,
                      "when a command reaches the plant: zero (physics waits for the "
                      "controller; the default), measured (its wall time from read to send) or "
                      "SECONDS after its measurement");
  addNumberOption(*command, "--cpu-scale", options->cpu_scale,
                  "with --latency measured: the measured times multiplied by this (a slower "
                  "computer)",
                  Range::above(0, 1000));
  command->add_flag("--allow-self-crossing", options->allow_self_crossing,
                    "accept a track centre line that crosses itself");
  command->callback([options]() { runRaceCommand(*options); });
}

}  // namespace kart::cli
