// `kart sim`: open-loop manoeuvres on the simulated kart.

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/commands.h"
#include "models/kart_params.h"
#include "sim/open_loop.h"
#include "sim/sim_vehicle.h"

namespace kart::cli {
namespace {

struct SimOptions {
  std::string track;
  std::string commands;
  std::string out;
  std::string config;
  std::string kart;
  int seed = -1;
  double start_speed = 0.0;
  bool allow_self_crossing = false;
};

nlohmann::json summaryOf(const sim::SimVehicle& vehicle, const SimOptions& options,
                         const std::string& track_name, double duration, double wall_seconds) {
  double max_speed = 0.0, max_lateral = 0.0;
  for (const sim::SimLogRow& row : vehicle.log()) {
    max_speed = std::max(max_speed, std::hypot(row.truth.vx, row.truth.vy));
    max_lateral = std::max(max_lateral, std::abs(row.truth.ay));
  }
  const sim::PlantState& s = vehicle.truth();
  const sim::CommandCounts& counts = vehicle.commandCounts();
  return {
      {"track", track_name.empty() ? nlohmann::json(nullptr) : nlohmann::json(track_name)},
      {"commands_file", options.commands},
      {"status", std::string(sim::toString(vehicle.status()))},
      {"status_time_s", vehicle.statusTime()},
      {"duration_s", duration},
      {"sim_time_s", vehicle.time()},
      {"wall_time_s", wall_seconds},
      {"real_time_factor", wall_seconds > 0.0 ? vehicle.time() / wall_seconds : 0.0},
      {"commands",
       {{"accepted", counts.accepted}, {"clamped", counts.clamped}, {"rejected", counts.rejected}}},
      {"final",
       {{"x", s.x},
        {"y", s.y},
        {"yaw", s.yaw},
        {"vx", s.vx},
        {"vy", s.vy},
        {"yaw_rate", s.yaw_rate}}},
      {"max_speed_mps", max_speed},
      {"max_abs_lateral_acceleration_mps2", max_lateral},
      {"log_rows", vehicle.log().size()}};
}

void runSim(const SimOptions& options) {
  OutputDirectory out_dir(options.out, OutputKind::kSim);
  const KartParams params = options.kart.empty() ? KartParams{} : loadKartParams(options.kart);
  sim::SimConfig config;
  if (!options.config.empty()) config = sim::loadSimConfig(options.config);
  if (options.seed >= 0) config.sensors.seed = options.seed;
  if (!(options.start_speed >= 0.0) || !std::isfinite(options.start_speed)) {
    throw InputError("--start-speed", 0, "", "must be a finite speed >= 0");
  }
  const sim::CommandSchedule schedule = sim::loadSchedule(options.commands);

  std::optional<Track> track;
  sim::StartState start{{0.0, 0.0, 0.0}, options.start_speed};
  if (!options.track.empty()) {
    TrackLoadOptions load_options;
    load_options.allow_self_crossing = options.allow_self_crossing;
    track = loadTrack(options.track, load_options);
    const CurveSample origin = track->evaluate(0.0);
    start.pose = {origin.x, origin.y, origin.heading};
  }

  const auto begin = std::chrono::steady_clock::now();
  sim::SimVehicle vehicle(params, config, start, track ? &*track : nullptr);
  sim::playSchedule(vehicle, schedule);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();

  const std::filesystem::path out(out_dir.path());
  sim::writeSimLog((out / "log.csv").string(), vehicle.log());
  writeFileAtomically((out / "sim_config.yaml").string(),
                      [&](std::ostream& file) { file << configToYaml(config); });
  const nlohmann::json summary =
      summaryOf(vehicle, options, track ? track->name() : "", schedule.duration(), wall);
  writeFileAtomically((out / "summary.json").string(),
                      [&](std::ostream& file) { file << summary.dump(2) << "\n"; });
  out_dir.commit();
  std::cout << "sim: " << summary["status"].get<std::string>() << " after " << vehicle.time()
            << " s (" << vehicle.log().size() << " log rows, "
            << summary["real_time_factor"].get<double>() << "x real time); commands clamped "
            << vehicle.commandCounts().clamped << ", rejected " << vehicle.commandCounts().rejected
            << "\n";
}

}  // namespace

void registerSimCommands(CLI::App& app) {
  auto options = std::make_shared<SimOptions>();
  CLI::App* command = app.add_subcommand(
      "sim", "open-loop manoeuvre on the simulated kart: DIR/log.csv, DIR/summary.json");
  command
      ->add_option("--commands", options->commands,
                   "CSV t,acc_cmd,beta,tv; each row holds until the next row's time")
      ->required();
  command->add_option("--out", options->out, "output directory")->required();
  command->add_option("--track", options->track,
                      "track file; the kart starts on its centre line at s = 0 (default: open "
                      "flat ground, start at the origin heading +x)");
  command->add_option("--config", options->config, "sim config YAML (see docs/formats.md)");
  command->add_option("--kart", options->kart, "kart parameter YAML (default models/kart.yaml)");
  addNumberOption(*command, "--seed", options->seed, "sensor noise seed (overrides the config)",
                  kSeedRange);
  addNumberOption(*command, "--start-speed", options->start_speed, "initial forward speed [m/s]",
                  Range{0, 30});
  command->add_flag("--allow-self-crossing", options->allow_self_crossing,
                    "accept a track centre line that crosses itself");
  command->callback([options]() { runSim(*options); });
}

}  // namespace kart::cli
