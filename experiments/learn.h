#pragma once
// Iterative learning (after Rosolia and Borrelli's learning MPC, Kabzan et al.'s
// learning-based MPC for racing and Jain et al.'s BayesRace): rounds of collect, train and
// race, each round's data collected by the controller the round before learned. Round 0's
// driver is the perturbed, randomised nominal NMPC (`kart collect`); round k >= 1's is the
// LbNMPC on round k-1's model, exploring: its caution relaxed and its speed cap past the
// data, its commands perturbed. Every round trains on the data of all rounds so far and
// races the model it trained; the nominal and the informed NMPC race on the same plant
// beside them, as the yardsticks (docs/gp.md). `kart learn` runs it, and so does `kart
// experiment` for an experiment that collects.
//
// DIR/learn.yaml, learn.json      the settings, and the keys of the settings and of the
//                                 track and kart files' contents: a later run into DIR must
//                                 have the same but for learning.rounds (it resumes, or
//                                 extends, the rounds)
// DIR/validation/                 the validation laps' collection (validation_laps > 0)
// DIR/references/{nominal,informed}/  their races
// DIR/round_K/data/               round K's collection (kart collect's files)
// DIR/round_K/gp/                 the model trained on rounds 0..K, with its train report
// DIR/round_K/race/               its race
// DIR/round_K/round.json          the round's figures, from its three steps
// DIR/result/                     the result, whole: rounds.csv and rounds.md (one row per
//                                 round), rounds.png (lap time and track violation per
//                                 round), model.json (the final model, with its train
//                                 report); each also at DIR/NAME, a link into result/
//
// Every step (a collection, a training, a race) is a directory written whole
// (common/output_directory.h) that records the key of its inputs: the run's settings and
// files and the contents of what the step reads (the model it drives, the data it trains
// on). A resumed run skips the steps complete with the same key and redoes the rest.

#include <functional>
#include <string>
#include <vector>

#include "common/output_directory.h"
#include "experiments/experiment.h"

namespace kart::experiments {

/// One round's figures (a row of the rounds table).
struct RoundResult {
  int round = 0;
  std::string driver;                  ///< who collected: "nominal" (round 0) or "gp"
  int data_laps = 0;                   ///< laps this round collected
  int collected_laps = 0;              ///< of those, completed (a collection can end early)
  double collect_violation_m = 0.0;    ///< the collection's largest track violation
  int samples = 0;                     ///< training samples, all rounds so far
  int sod_dvy = 0, sod_dyaw_rate = 0;  ///< the model's SoD sizes
  double nn_rmse_dvy = 0.0, nn_rmse_dyaw_rate = 0.0;  ///< validation RMSE of the local GPs
  int laps_completed = 0, laps_requested = 0;         ///< of its race
  std::vector<double> lap_times_s;
  double flying_lap_s = 0.0;  ///< mean of the race's laps but the first (0: none)
  double max_violation_m = 0.0;
  bool safe_stop = false;
  int solver_failures = 0;
  double one_step_rmse_vy = 0.0, one_step_rmse_yaw_rate = 0.0;
  double solve_ms_mean = 0.0, solve_ms_max = 0.0;
  double coverage = 0.0;  ///< share of the race's plan nodes where the GP has data
};

/// What a learning run gives.
struct LearningOutcome {
  std::vector<RoundResult> rounds;
  double nominal_flying_lap_s = 0.0;   ///< the nominal NMPC's on the same plant
  double informed_flying_lap_s = 0.0;  ///< the informed NMPC's
  std::string final_model;             ///< DIR/model.json
};

/// The data laps a config drives: round 0's, the later rounds', the validation laps.
int learningDataLaps(const ExperimentConfig& config);

/// How a learning run is placed and finished besides its settings.
struct LearningOptions {
  /// Where the run's directory may lie (an experiment's learning/ lies inside it).
  OutputClaim claim;
  /// Called with the result's directory before it is put in place, to add to it (the
  /// figure rounds.png); an exception leaves the previous result.
  std::function<void(const std::string& result_dir)> finish;
};

/// Runs the rounds of `config` (its collect_laps > 0: round 0's laps; learning: the later
/// rounds; the race: what each round races) into `out_dir`, resuming the steps complete
/// with the same inputs. Progress lines go to stdout. Throws InputError for bad settings
/// (e.g. over the data budget), a directory that is not a learning run's, or one of other
/// settings or input files.
LearningOutcome runLearning(const ExperimentConfig& config, const std::string& source,
                            const std::string& out_dir, const LearningOptions& options = {});

}  // namespace kart::experiments
