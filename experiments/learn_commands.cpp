// `kart learn`: iterative learning, rounds of collect, train and race (experiments/learn.h).

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "common/child_process.h"
#include "common/config.h"
#include "common/input_error.h"
#include "experiments/commands.h"
#include "experiments/learn.h"

namespace kart::cli {
namespace {

struct LearnOptions {
  std::string track, out, config, mismatch, kart;
  int rounds = -1;  ///< < 0: the config's
  CLI::Option* rounds_option = nullptr;
  int seed = -1;  ///< < 0: the config's
  bool figure = true;
};

/// The figure script: $KART_LEARNING_SCRIPT, else the source tree's.
std::string learningScript() {
  if (const char* path = std::getenv("KART_LEARNING_SCRIPT")) return path;
  return KART_LEARNING_SCRIPT;
}

void runLearn(const LearnOptions& options) {
  experiments::ExperimentConfig config;
  // A learning run collects (ten laps, the paper's) and races the LbNMPC unless told.
  config.collect_laps = 10;
  config.race.controller = ControllerKind::kGp;
  const std::string source = options.config.empty() ? "learn options" : options.config;
  if (!options.config.empty()) loadConfigFile(options.config, config);
  config.track = options.track;
  if (!options.kart.empty()) config.kart = options.kart;
  if (!options.mismatch.empty()) loadConfigFile(options.mismatch, config.mismatch);
  if (options.seed >= 0) config.collect_seed = options.seed;
  if (options.rounds_option->count() > 0) {
    if (options.rounds < 0) throw InputError("--rounds", 0, "", "must be >= 0");
    config.learning.rounds = options.rounds;
  }
  experiments::LearningOptions learning;
  if (options.figure) {
    const std::string title = config.track + ", seed " + std::to_string(config.collect_seed);
    learning.finish = [title](const std::string& result) {
      const std::string rounds = (std::filesystem::path(result) / "rounds").string();
      ChildProcess script({figurePython(), learningScript(), "--table", rounds + ".csv", "--out",
                           rounds + ".png", "--title", title},
                          "");
      if (!script.waitInterruptibly().success()) {
        std::cerr << "kart: learn: the figure failed (its reason is above); the rounds are "
                     "kept, the result is not: kart learn --no-figure writes it without\n";
        throw ExitCode{1};
      }
    };
  }
  const experiments::LearningOutcome outcome =
      experiments::runLearning(config, source, options.out, learning);
  std::cout << "learn: " << outcome.rounds.size() << " round(s) -> " << options.out
            << "/rounds.md, rounds.csv" << (options.figure ? ", rounds.png" : "")
            << "; the final model " << outcome.final_model << "\n";
}

}  // namespace

void registerLearnCommands(CLI::App& app) {
  auto options = std::make_shared<LearnOptions>();
  CLI::App* command = app.add_subcommand(
      "learn",
      "iterative learning: rounds of collect (round 0 the nominal NMPC, then the last "
      "round's LbNMPC exploring), train on all data, race; resumable: DIR/rounds.md, "
      "rounds.csv, rounds.png, model.json");
  command->add_option("--track", options->track, "track file")->required();
  command->add_option("--out", options->out, "output directory (started again: resumes)")
      ->required();
  options->rounds_option = addNumberOption(*command, "--rounds", options->rounds,
                                           "rounds after round 0 (default 2)", Range{0, 100});
  command->add_option("--config", options->config,
                      "experiment YAML (docs/campaigns.md): collect_laps, learning, collect, "
                      "train, race, ...");
  command->add_option("--mismatch", options->mismatch,
                      "YAML of how the plant differs from the model (configs/mismatch_*.yaml)");
  addNumberOption(*command, "--seed", options->seed,
                  "seed of round 0's data (later rounds: + 1000 k)", kSeedRange);
  command->add_option("--kart", options->kart, "kart parameter YAML (default models/kart.yaml)");
  command->add_flag("!--no-figure", options->figure, "write the tables only");
  command->callback([options]() { runLearn(*options); });
}

}  // namespace kart::cli
