#pragma once
// The GP's data set (docs/formats.md, `kart collect` and `kart train`): one sample per
// control period with the kart's pose, its estimated velocities, the commands in force and
// the accelerations the GP learns. The targets come from the sensor pipeline: vy smoothed
// with the IMU's ay - r vx as its rate, the yaw rate smoothed alone (RTS smoother), as on
// the real kart. `kart collect` (simulator) and kart_node (the real kart, docs/hardware.md)
// both build their data sets with it.

#include <string>
#include <vector>

#include "models/rts_smoother.h"

namespace kart {

/// One sample of the data set.
struct DataSample {
  double time = 0.0;                            ///< [s]
  int lap = 1;                                  ///< the lap it was recorded in, from 1
  double x = 0.0, y = 0.0, yaw = 0.0;           ///< measured pose (map frame) [m, rad]
  double s = 0.0, e_y = 0.0, e_psi = 0.0;       ///< the pose in Frenet coordinates [m, rad]
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;    ///< the pipeline's (smoothed) estimates
  double acc_cmd = 0.0, steer = 0.0, tv = 0.0;  ///< the commands in force [m/s^2, rad, m/s^2]
  double dvy = 0.0, dyaw_rate = 0.0;            ///< the pipeline's targets [m/s^2, rad/s^2]
  double true_vx = 0.0, true_vy = 0.0, true_yaw_rate = 0.0;  ///< the plant's, when known
  double true_dvy = 0.0, true_dyaw_rate = 0.0;
};

/// The measured signals of one stretch of samples, one entry per sample.
struct SampledSignals {
  std::vector<double> time;              ///< when each was measured [s]
  std::vector<double> vx, vy, yaw_rate;  ///< body-frame velocities [m/s, rad/s]
  std::vector<double> ay;                ///< the IMU's lateral acceleration [m/s^2]

  void push(double t, double vx_m_per_s, double vy_m_per_s, double yaw_rate_rad_per_s,
            double ay_mps2) {
    time.push_back(t);
    vx.push_back(vx_m_per_s);
    vy.push_back(vy_m_per_s);
    yaw_rate.push_back(yaw_rate_rad_per_s);
    ay.push_back(ay_mps2);
  }
  std::size_t size() const { return vx.size(); }
};

/// The smoothers of the sensor pipeline.
struct TargetSmoothing {
  SmootherSettings vy_smoother{40.0, 0.02, 0.3};         ///< vy [m/s], IMU-fused rate
  SmootherSettings yaw_rate_smoother{40.0, 0.005, 1.0};  ///< yaw rate [rad/s]

  template <class Visitor>
  void visit(Visitor& v) {
    v("vy_smoother", vy_smoother, "RTS smoother of vy (rates from the IMU: ay - r vx)");
    v("yaw_rate_smoother", yaw_rate_smoother, "RTS smoother of the yaw rate");
  }
};

/// The IMU's measurement of dvy/dt: ay - r vx [m/s^2] (the vy smoother's rate).
inline double lateralRate(double ay, double yaw_rate, double vx) { return ay - yaw_rate * vx; }

/// The smoothed vy and yaw rate, with their rates (the targets dvy/dt, d yaw_rate/dt).
struct SmoothedTargets {
  SmoothedSignal vy, yaw_rate;
};

/// The sensor pipeline on `signals` sampled every `dt` [s] (their times unused). Throws
/// std::invalid_argument for fewer than two samples or bad settings.
SmoothedTargets smoothTargets(const SampledSignals& signals, double dt,
                              const TargetSmoothing& smoothing);
/// The same on the signals' own times (increasing, spaced unevenly).
SmoothedTargets smoothTargetsAt(const SampledSignals& signals, const TargetSmoothing& smoothing);

/// Sets the samples' vy, yaw_rate, dvy and dyaw_rate from `targets` (one entry per sample).
void applyTargets(const SmoothedTargets& targets, DataSample* samples, std::size_t count);

/// The data set's column names, in order; without the true_* columns if `with_truth` is
/// false (data from the real kart).
std::vector<std::string> datasetColumns(bool with_truth = true);

/// Writes the data set to `path` (CSV) atomically.
void writeDataset(const std::string& path, const std::vector<DataSample>& samples,
                  bool with_truth = true);

}  // namespace kart
