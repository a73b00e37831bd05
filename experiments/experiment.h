#pragma once
// One experiment: on one track and one plant, optionally collect GP training (and
// validation) data and train a model on it, then race. It is the unit of a campaign: each
// run of `kart campaign` is one `kart experiment --config RUN.yaml --out DIR` process, and
// its outcome is DIR/result.json (docs/campaigns.md).

#include <string>

#include "experiments/collect.h"
#include "experiments/race.h"
#include "experiments/train.h"
#include "sim/sim_config.h"

namespace kart::experiments {

/// Everything one experiment does. Paths are as given (relative to the working directory).
struct ExperimentConfig {
  std::string track = "tracks/indoor180.csv";  ///< track file (racetrack-database CSV)
  std::string kart;                            ///< kart parameter YAML; "": the built-in parameters
  bool allow_self_crossing = false;            ///< accept a centre line that crosses itself
  /// How the plant differs from the nominal model: one plant for every stage, so this is
  /// what collect.race.sim.mismatch and race.sim.mismatch are set to (set it here only).
  sim::MismatchConfig mismatch;
  int collect_laps = 0;     ///< > 0: collect this many laps, train, race the trained model
  int collect_seed = 1;     ///< seed of the training data's noise, perturbations, lap settings
  int validation_laps = 0;  ///< > 0: a validation set of this many laps (else the training set)
  int validation_seed = 2;  ///< its seed
  CollectConfig collect;    ///< the data-collecting driver (its plant's mismatch: see above)
  TrainConfig train;        ///< how the GP is trained
  int laps = 3;             ///< laps raced
  RaceConfig race;          ///< the race (its gp_model is the trained one when collecting)

  template <class Visitor>
  void visit(Visitor& v) {
    v("track", track, "track file");
    v("kart", kart, "kart parameter YAML; empty: the built-in parameters");
    v("allow_self_crossing", allow_self_crossing, "accept a self-crossing centre line");
    v("mismatch", mismatch, "the plant of every stage (not race.sim.mismatch)");
    v("collect_laps", collect_laps, "> 0: collect, train and race the trained GP");
    v("collect_seed", collect_seed, "seed of the training data");
    v("validation_laps", validation_laps, "> 0: laps of validation data (else: training data)");
    v("validation_seed", validation_seed, "seed of the validation data");
    v("collect", collect, "the data-collecting driver");
    v("train", train, "GP training");
    v("laps", laps, "laps to race");
    v("race", race, "the race");
  }
};

/// Throws InputError naming `source` and the field if the experiment cannot run: counts out
/// of range, a mismatch set inside a stage, a gp race without a model (or with one while
/// collecting), a bad race config. Does not read files.
void validateExperimentConfig(const ExperimentConfig& config, const std::string& source);

/// Runs the experiment into `out_dir`: data_train/ and data_validation/ (kart collect's
/// files), gp/model.json with its train report, race/ (kart race's files), and last
/// result.json, {"status": "ok", "wall_time_s": ...}, written atomically: its presence says
/// the run is complete. Progress lines go to stdout.
/// Throws InputError for bad input (files included).
void runExperiment(const ExperimentConfig& config, const std::string& source,
                   const std::string& out_dir);

}  // namespace kart::experiments
