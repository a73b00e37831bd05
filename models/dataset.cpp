#include "models/dataset.h"

#include <iomanip>
#include <ostream>
#include <stdexcept>

#include "common/atomic_file.h"

namespace kart {

namespace {

/// The IMU's measurements of dvy/dt, one per sample.
std::vector<double> lateralRates(const SampledSignals& signals) {
  std::vector<double> rate(signals.size());
  for (std::size_t k = 0; k < rate.size(); ++k) {
    rate[k] = lateralRate(signals.ay[k], signals.yaw_rate[k], signals.vx[k]);
  }
  return rate;
}

}  // namespace

SmoothedTargets smoothTargets(const SampledSignals& signals, double dt,
                              const TargetSmoothing& smoothing) {
  return {smoothSignal(signals.vy, lateralRates(signals), dt, smoothing.vy_smoother),
          smoothSignal(signals.yaw_rate, {}, dt, smoothing.yaw_rate_smoother)};
}

SmoothedTargets smoothTargetsAt(const SampledSignals& signals, const TargetSmoothing& smoothing) {
  return {smoothSignalAt(signals.time, signals.vy, lateralRates(signals), smoothing.vy_smoother),
          smoothSignalAt(signals.time, signals.yaw_rate, {}, smoothing.yaw_rate_smoother)};
}

void applyTargets(const SmoothedTargets& targets, DataSample* samples, std::size_t count) {
  if (targets.vy.value.size() != count || targets.yaw_rate.value.size() != count) {
    throw std::invalid_argument("applyTargets: one target per sample");
  }
  for (std::size_t k = 0; k < count; ++k) {
    samples[k].vy = targets.vy.value[k];
    samples[k].dvy = targets.vy.rate[k];
    samples[k].yaw_rate = targets.yaw_rate.value[k];
    samples[k].dyaw_rate = targets.yaw_rate.rate[k];
  }
}

std::vector<std::string> datasetColumns(bool with_truth) {
  std::vector<std::string> columns = {"t",     "lap",   "x",   "y",        "yaw",      "s",
                                      "e_y",   "e_psi", "vx",  "vy",       "yaw_rate", "acc_cmd",
                                      "steer", "tv",    "dvy", "dyaw_rate"};
  if (with_truth) {
    columns.insert(columns.end(),
                   {"true_vx", "true_vy", "true_yaw_rate", "true_dvy", "true_dyaw_rate"});
  }
  return columns;
}

void writeDataset(const std::string& path, const std::vector<DataSample>& samples,
                  bool with_truth) {
  writeFileAtomically(path, [&](std::ostream& file) {
    const std::vector<std::string> columns = datasetColumns(with_truth);
    for (std::size_t i = 0; i < columns.size(); ++i) file << (i ? "," : "") << columns[i];
    file << '\n';
    for (const DataSample& d : samples) {
      // Times of the real kart are ROS times (about 1.8e9 s): fixed decimals, not digits.
      file << std::fixed << std::setprecision(4) << d.time << std::defaultfloat
           << std::setprecision(10) << ',' << d.lap << ',' << d.x << ',' << d.y << ',' << d.yaw
           << ',' << d.s << ',' << d.e_y << ',' << d.e_psi << ',' << d.vx << ',' << d.vy << ','
           << d.yaw_rate << ',' << d.acc_cmd << ',' << d.steer << ',' << d.tv << ',' << d.dvy << ','
           << d.dyaw_rate;
      if (with_truth) {
        file << ',' << d.true_vx << ',' << d.true_vy << ',' << d.true_yaw_rate << ',' << d.true_dvy
             << ',' << d.true_dyaw_rate;
      }
      file << '\n';
    }
  });
}

}  // namespace kart
