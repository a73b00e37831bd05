#pragma once
// A forward-backward (Rauch-Tung-Striebel) smoother for one signal on a time grid:
// the state [q, dq/dt] follows a white-noise-acceleration model, measurements of q (and, where
// a sensor gives it, of dq/dt) come with their own noise. The smoothed dq/dt is how the data
// pipeline estimates accelerations from sampled velocities, as on the real kart.

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <vector>

#include "common/range.h"

namespace kart {

/// Noise levels of the smoother (standard deviations).
struct SmootherSettings {
  double acceleration_noise = 20.0;  ///< of d^2q/dt^2 as white noise [unit/s^2 / sqrt(Hz)]
  double value_noise = 0.02;         ///< of the measurements of q [unit]
  double rate_noise = 0.3;           ///< of the measurements of dq/dt [unit/s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("acceleration_noise", acceleration_noise, "white-noise second derivative [u/s^2/sqrt(Hz)]",
      Range::above(0, 1e6));
    v("value_noise", value_noise, "std of the measured values [u]", Range::above(0, 1e3));
    v("rate_noise", rate_noise, "std of the measured rates [u/s]", Range::above(0, 1e3));
  }
};

/// The smoothed values and rates.
struct SmoothedSignal {
  std::vector<double> value;
  std::vector<double> rate;
};

/// Smooths `values` (one per step of `dt` [s]) and, if `rates` is not empty (then one per
/// step), also uses them as measurements of dq/dt. Throws std::invalid_argument for
/// mismatched sizes, fewer than two samples or non-positive settings.
SmoothedSignal smoothSignal(const std::vector<double>& values, const std::vector<double>& rates,
                            double dt, const SmootherSettings& settings);

/// The same on samples at `times` [s] (increasing; one per value), spaced unevenly (the
/// real kart's observations reach the control loop with the jitter of the estimate's grid).
/// Throws std::invalid_argument also for times not increasing.
SmoothedSignal smoothSignalAt(const std::vector<double>& times, const std::vector<double>& values,
                              const std::vector<double>& rates, const SmootherSettings& settings);

/// The causal counterpart of smoothSignalAt, for estimates while the kart drives: the same
/// Kalman filter, its estimate of each sample smoothed by an RTS pass over the `lag` samples
/// after it, so that sample k's estimate is known when sample k + lag arrives (lag 0: the
/// filter alone). Costs O(lag) per sample and allocates nothing after construction.
class FixedLagSmoother {
 public:
  /// Throws std::invalid_argument for lag < 0 or non-positive noise levels.
  FixedLagSmoother(const SmootherSettings& settings, int lag);

  /// Adds the measurement `value` at time `t` [s] (after the last one's), with a measured
  /// rate `rate` if finite (NaN: none). Throws std::invalid_argument for t not increasing.
  void push(double t, double value, double rate = std::numeric_limits<double>::quiet_NaN());
  /// Forgets every sample (a new stretch of data starts).
  void reset();
  /// Whether lag + 1 samples have arrived, so that estimate() answers.
  bool ready() const;
  /// The smoothed value and rate of the sample `lag` samples before the newest.
  struct Estimate {
    double time = 0.0;  ///< that sample's [s]
    double value = 0.0;
    double rate = 0.0;
  };
  /// That estimate. Throws std::logic_error before ready().
  Estimate estimate() const;
  int lag() const { return static_cast<int>(window_.size()) - 1; }

 private:
  struct Entry {
    double time = 0.0;
    Eigen::Vector2d predicted, filtered;
    Eigen::Matrix2d predicted_cov, filtered_cov;
  };
  SmootherSettings settings_;
  std::vector<Entry> window_;  ///< a ring of the last lag + 1 samples
  std::size_t count_ = 0;      ///< samples since the start or reset()
  Eigen::Vector2d x_;
  Eigen::Matrix2d p_;
};

}  // namespace kart
