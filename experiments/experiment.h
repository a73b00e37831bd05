#pragma once
// One experiment: on one track and one plant, optionally collect GP training (and
// validation) data and train a model on it, then race. It is the unit of a campaign: each
// run of `kart campaign` is one `kart experiment --config RUN.yaml --out DIR` process, and
// its outcome is DIR/result.json (docs/campaigns.md).

#include <string>

#include "common/content_hash.h"
#include "common/range.h"
#include "experiments/collect.h"
#include "experiments/race.h"
#include "experiments/train.h"
#include "sim/sim_config.h"

namespace kart::experiments {

/// How the LbNMPC drives while it collects the data of a later learning round: less
/// cautious and with a speed cap past its data than when it races, its commands perturbed
/// and its reference line and terminal weights varied per lap as round 0's nominal
/// driver's are, so that the data reach past the envelope it races in.
struct ExplorationSettings {
  PerturbationConfig perturbation;  ///< as round 0's by default
  double line_offset_max_m = 0.5;   ///< |shift| of the reference line per lap [m]
  double weight_decades = 0.5;      ///< terminal weights scaled by 10^U(-w, w) per lap
  /// The exploring driver's caution: by default the racing bound at a third of the racing
  /// weight (docs/gp.md).
  CautiousSettings cautious{0.03, kCoverageNoiseMultiple};
  double speed_margin_m_per_s = 0.5;  ///< the speed cap this far past the data's fastest [m/s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("perturbation", perturbation, "perturbations of the exploring LbNMPC's commands");
    v("line_offset_max_m", line_offset_max_m, "largest |shift| of the reference line [m]",
      Range{0, 100});
    v("weight_decades", weight_decades, "terminal weights scaled by 10^U(-w, w)", Range{0, 6});
    v("cautious", cautious, "the exploring LbNMPC's caution");
    v("speed_margin_m_per_s", speed_margin_m_per_s,
      "speed cap this far past the data's fastest vx [m/s]", Range{0, 50});
  }
};

/// The learning rounds after round 0 of an experiment that collects (experiments/learn.h).
struct LearningSettings {
  /// Rounds after round 0, each collecting with the last round's LbNMPC, training on all
  /// the data so far and racing (0: the paper's pipeline, collect once and race).
  int rounds = 2;
  int round_laps = 3;        ///< laps each of those rounds collects
  int data_lap_budget = 20;  ///< the most laps of driving for data, all rounds and validation
  /// Whether later rounds fit the GPs' hyperparameters again; by default they keep round
  /// 0's and only add data, as Kabzan et al.'s online GP (why: docs/gp.md).
  bool refit_hyperparameters = false;
  ExplorationSettings explore;

  template <class Visitor>
  void visit(Visitor& v) {
    v("rounds", rounds, "rounds after round 0, each collecting with the last LbNMPC",
      Range{0, 100});
    v("round_laps", round_laps, "laps each of those rounds collects", Range{1, 100});
    v("data_lap_budget", data_lap_budget,
      "the most laps driven for data (rounds and validation together)", Range{0, 10000});
    v("refit_hyperparameters", refit_hyperparameters,
      "later rounds fit the hyperparameters again (false: keep round 0's)");
    v("explore", explore, "how the LbNMPC drives while collecting");
  }
};

/// Everything one experiment does. Paths are as given (relative to the working directory).
struct ExperimentConfig {
  std::string track = "tracks/indoor180.csv";  ///< track file (racetrack-database CSV)
  std::string kart;                            ///< kart parameter YAML; "": the built-in parameters
  bool allow_self_crossing = false;            ///< accept a centre line that crosses itself
  /// How the plant differs from the nominal model: one plant for every stage, so this is
  /// what collect.race.sim.mismatch and race.sim.mismatch are set to (set it here only).
  sim::MismatchConfig mismatch;
  int collect_laps = 0;       ///< > 0: collect this many laps (round 0), learn, race the model
  int collect_seed = 1;       ///< seed of the training data's noise, perturbations, lap settings
  int validation_laps = 0;    ///< > 0: a validation set of this many laps (else the training set)
  int validation_seed = 2;    ///< its seed
  CollectConfig collect;      ///< the data-collecting driver (its plant's mismatch: see above)
  TrainConfig train;          ///< how the GP is trained
  LearningSettings learning;  ///< the rounds after round 0 (with collect_laps > 0)
  int laps = 3;               ///< laps raced
  RaceConfig race;            ///< the race (its gp_model is the trained one when collecting)

  template <class Visitor>
  void visit(Visitor& v) {
    v("track", track, "track file");
    v("kart", kart, "kart parameter YAML; empty: the built-in parameters");
    v("allow_self_crossing", allow_self_crossing, "accept a self-crossing centre line");
    v("mismatch", mismatch, "the plant of every stage (not race.sim.mismatch)");
    v("collect_laps", collect_laps, "> 0: collect, train and race the trained GP", Range{0, 1000});
    v("collect_seed", collect_seed, "seed of the training data", Range{0, 2147483647});
    v("validation_laps", validation_laps, "> 0: laps of validation data (else: training data)",
      Range{0, 1000});
    v("validation_seed", validation_seed, "seed of the validation data", Range{0, 2147483647});
    v("collect", collect, "the data-collecting driver");
    v("train", train, "GP training");
    v("learning", learning, "the learning rounds after round 0 (with collect_laps > 0)");
    v("laps", laps, "laps to race", Range{1, 100});
    v("race", race, "the race");
  }
};

/// Throws InputError naming `source` and the field if the experiment cannot run: counts out
/// of range, a mismatch set inside a stage, a gp race without a model (or with one while
/// collecting), a bad race config. Does not read files.
void validateExperimentConfig(const ExperimentConfig& config, const std::string& source);

/// The experiment's stages with its one plant (`mismatch`) set in each.
ExperimentConfig withPlant(ExperimentConfig config);

/// The key of an experiment's inputs: its settings with each file they name (track, kart,
/// race.gp_model) counted by its contents, so that equal inputs give equal keys however
/// their paths are spelt, and an edited file a new key.
std::string experimentKey(const ExperimentConfig& config, FileKeyCache* cache = nullptr);

/// Runs the experiment into `out_dir` (new, empty or an experiment's; resumed step by
/// step): with collect_laps > 0 the learning rounds into learning/ (experiments/learn.h)
/// and the last round's model and race copied to gp/ and race/, else race/ (kart race's
/// files), each written whole; last result.json, {"status": "ok", "key": experimentKey,
/// "wall_time_s": ...}, written atomically: the run is complete if it is there with the
/// key of the run's inputs. Progress lines go to stdout.
/// Throws InputError for bad input (files included).
void runExperiment(const ExperimentConfig& config, const std::string& source,
                   const std::string& out_dir);

}  // namespace kart::experiments
