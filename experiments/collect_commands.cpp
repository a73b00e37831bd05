// `kart collect`: data for the GP, driven by the randomised, perturbed nominal NMPC.

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>

#include "common/config.h"
#include "common/output_directory.h"
#include "experiments/collect.h"
#include "experiments/commands.h"

namespace kart::cli {
namespace {

struct CollectOptions {
  std::string track;
  int laps = 10;
  int seed = 1;
  std::string out;
  std::string config;
  std::string kart;
  std::string mismatch;
};

void runCollect(const CollectOptions& options) {
  OutputDirectory out(options.out, OutputKind::kCollect);
  const Track track = loadTrack(options.track);
  const KartParams params = options.kart.empty() ? KartParams{} : loadKartParams(options.kart);
  experiments::CollectConfig config;
  if (!options.config.empty()) loadConfigFile(options.config, config);
  if (!options.mismatch.empty()) loadConfigFile(options.mismatch, config.race.sim.mismatch);
  experiments::validateCollectConfig(config,
                                     options.config.empty() ? "collect options" : options.config);
  const experiments::CollectOutcome outcome =
      experiments::collectData(track, params, config, options.laps, options.seed, out.path());
  out.commit();
  std::cout << std::setprecision(3) << "collect: " << track.name() << ", " << outcome.laps_completed
            << "/" << options.laps << " laps"
            << (outcome.restarts > 0 ? " (" + std::to_string(outcome.restarts) + " restarts)" : "")
            << ", " << outcome.samples.size() << " samples; target RMSE dvy " << outcome.rmse_dvy
            << " m/s^2, dyaw_rate " << outcome.rmse_dyaw_rate << " rad/s^2 (noise-free pipeline "
            << outcome.rmse_dvy_noise_free << ", " << outcome.rmse_dyaw_rate_noise_free
            << "); max track violation " << outcome.max_track_violation_m << " m\n";
}

}  // namespace

void registerCollectCommands(CLI::App& app) {
  auto options = std::make_shared<CollectOptions>();
  CLI::App* command = app.add_subcommand(
      "collect", "GP training data from randomised NMPC laps: DIR/dataset.csv, DIR/summary.json");
  command->add_option("--track", options->track, "track file")->required();
  addNumberOption(*command, "--laps", options->laps, "laps to drive (default 10)", kLapsRange);
  addNumberOption(*command, "--seed", options->seed,
                  "seed of noise, perturbations and lap settings", kSeedRange);
  command->add_option("--out", options->out, "output directory")->required();
  command->add_option("--config", options->config,
                      "collect config YAML: race, perturbation, randomisation, smoothers");
  command->add_option("--kart", options->kart, "kart parameter YAML (default models/kart.yaml)");
  command->add_option("--mismatch", options->mismatch,
                      "YAML of how the plant differs from the model (configs/mismatch_*.yaml)");
  command->callback([options]() { runCollect(*options); });
}

}  // namespace kart::cli
