#pragma once
// Data collection for the GP (docs/method.md, steps 1-2): the nominal NMPC drives laps close to
// the limit with per-lap randomised settings and bounded random perturbations of its
// commands, like a human driver; the sensor streams, sampled on the 20 Hz control grid, go
// through the RTS smoother, which estimates the accelerations the GP learns.

#include <string>
#include <vector>

#include "common/range.h"
#include "experiments/race.h"
#include "models/dataset.h"

namespace kart::experiments {

/// Ornstein-Uhlenbeck perturbations added to the NMPC's commands (then clamped to the
/// actuator limits by the vehicle): standard deviations and correlation time.
struct PerturbationConfig {
  double acc_std = 0.3;        ///< [m/s^2]
  double steer_std = 0.02;     ///< [rad]
  double tv_std = 0.3;         ///< [m/s^2]
  double correlation_s = 0.5;  ///< [s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("acc_std", acc_std, "std of the acceleration perturbation [m/s^2]", Range{0, 10});
    v("steer_std", steer_std, "std of the steering perturbation [rad]", Range{0, 1});
    v("tv_std", tv_std, "std of the torque-vectoring perturbation [m/s^2]", Range{0, 10});
    v("correlation_s", correlation_s, "correlation time of the perturbations [s]",
      Range::above(0, 100));
  }
};

/// Ranges the settings of each lap are drawn from (uniformly).
struct LapRandomisation {
  double grip_scale_min = 0.8, grip_scale_max = 1.0;  ///< the model's believed grip: speed
  double line_offset_max_m = 0.5;                     ///< |shift| of the reference line
  double weight_decades = 0.5;                        ///< terminal weights scaled by 10^U(-w, w)

  template <class Visitor>
  void visit(Visitor& v) {
    v("grip_scale_min", grip_scale_min, "lowest scale of the model's believed grip",
      Range{0.1, 10});
    v("grip_scale_max", grip_scale_max, "highest scale of the model's believed grip",
      Range{0.1, 10});
    v("line_offset_max_m", line_offset_max_m, "largest |shift| of the reference line [m]",
      Range{0, 100});
    v("weight_decades", weight_decades, "terminal weights scaled by 10^U(-w, w)", Range{0, 6});
  }
};

/// Everything `kart collect` needs besides the track, kart, laps and seed.
struct CollectConfig {
  RaceConfig race;
  PerturbationConfig perturbation;
  LapRandomisation randomisation;
  TargetSmoothing targets;  ///< the sensor pipeline
  /// A run that ends before its laps (the kart off the track, a safe stop) is followed by a
  /// new one from the start line for the laps left, the lost lap counted as driven: as a
  /// driver collecting data goes on after a spin. Its data are kept (smoothed on their own).
  bool restart_after_crash = true;

  CollectConfig();

  template <class Visitor>
  void visit(Visitor& v) {
    v("race", race, "the driver and the plant (sensor noise on by default)");
    v("perturbation", perturbation, "");
    v("randomisation", randomisation, "");
    targets.visit(v);  // vy_smoother, yaw_rate_smoother at this level
    v("restart_after_crash", restart_after_crash,
      "after a run that ends early, start again from the start line for the laps left");
  }
};

/// What a collection gives.
struct CollectOutcome {
  std::vector<DataSample> samples;
  RaceOutcome race;                    ///< the first run's (the whole collection without a crash)
  int laps_completed = 0;              ///< over every run
  int restarts = 0;                    ///< runs started again after one ended early
  double max_track_violation_m = 0.0;  ///< over every run
  double rmse_dvy = 0.0, rmse_dyaw_rate = 0.0;  ///< smoothed targets vs truth, sensors as set
  double rmse_dvy_noise_free = 0.0, rmse_dyaw_rate_noise_free = 0.0;  ///< same pipeline on truth
};

/// Throws InputError naming the field for a config out of its ranges or contradicting
/// itself (grip_scale_min above grip_scale_max), its race included (under "race.").
void validateCollectConfig(const CollectConfig& config, const std::string& source);

/// Drives `laps` laps and builds the data set; with `out_dir` not empty writes
/// DIR/dataset.csv, DIR/summary.json and the race files (a restart's in DIR/restart_K/).
/// `seed` sets the sensor noise, the perturbations and the lap settings.
CollectOutcome collectData(const Track& track, const KartParams& params,
                           const CollectConfig& config, int laps, int seed,
                           const std::string& out_dir);

}  // namespace kart::experiments
