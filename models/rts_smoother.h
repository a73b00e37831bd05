#pragma once
// A forward-backward (Rauch-Tung-Striebel) smoother for one signal on a time grid:
// the state [q, dq/dt] follows a white-noise-acceleration model, measurements of q (and, where
// a sensor gives it, of dq/dt) come with their own noise. The smoothed dq/dt is how the data
// pipeline estimates accelerations from sampled velocities, as on the real kart.

#include <Eigen/Core>
#include <vector>

namespace kart {

/// Noise levels of the smoother (standard deviations).
struct SmootherSettings {
  double acceleration_noise = 20.0;  ///< of d^2q/dt^2 as white noise [unit/s^2 / sqrt(Hz)]
  double value_noise = 0.02;         ///< of the measurements of q [unit]
  double rate_noise = 0.3;           ///< of the measurements of dq/dt [unit/s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("acceleration_noise", acceleration_noise, "white-noise second derivative [u/s^2/sqrt(Hz)]");
    v("value_noise", value_noise, "std of the measured values [u]");
    v("rate_noise", rate_noise, "std of the measured rates [u/s]");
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

}  // namespace kart
