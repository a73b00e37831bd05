#include "controller/hardware/dataset_recorder.h"

#include <cmath>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateRecorderSettings(const RecorderSettings& settings, const std::string& source) {
  checkRanges(settings, source);
}

DatasetRecorder::DatasetRecorder(const Track& track, double period_s,
                                 const RecorderSettings& settings)
    : track_(track), period_s_(period_s), settings_(settings), laps_(track) {
  requirePositive(period_s, "dataset recorder", "period_s");
  validateRecorderSettings(settings, "dataset recorder");
}

void DatasetRecorder::add(const Observation& o, const Command& in_force) {
  laps_.update({o.x, o.y, o.yaw}, o.time);
  if (o.vx < settings_.min_speed_m_per_s) {
    interrupt();
    return;
  }
  if (open_) {
    const double gap = o.time - stretches_.back().samples.back().time;
    if (!(gap > 0.0) || gap > settings_.max_gap_periods * period_s_) interrupt();
  }
  if (!open_) {
    stretches_.emplace_back();
    open_ = true;
  }
  DataSample d;
  d.time = o.time;
  d.lap = static_cast<int>(laps_.lapTimes().size()) + 1;
  d.x = o.x, d.y = o.y, d.yaw = o.yaw;
  const FrenetPose& frenet = laps_.frenet();
  d.s = frenet.s, d.e_y = frenet.e_y, d.e_psi = frenet.e_psi;
  d.vx = o.vx, d.vy = o.vy, d.yaw_rate = o.yaw_rate;
  d.acc_cmd = in_force.acc, d.steer = in_force.steer, d.tv = in_force.tv;
  Stretch& stretch = stretches_.back();
  stretch.samples.push_back(d);
  stretch.measured.push(o.time, o.vx, o.vy, o.yaw_rate, o.ay);
}

void DatasetRecorder::interrupt() { open_ = false; }

void DatasetRecorder::offer(ObservationVerdict verdict,
                            const std::optional<Observation>& observation,
                            const std::optional<Command>& in_force) {
  if (verdict == ObservationVerdict::kNotNewer) return;
  if (verdict == ObservationVerdict::kAccepted && observation && in_force) {
    add(*observation, *in_force);
  } else {
    interrupt();
  }
}

int DatasetRecorder::samples() const {
  int n = 0;
  for (const Stretch& s : stretches_) n += static_cast<int>(s.samples.size());
  return n;
}

std::vector<DataSample> DatasetRecorder::dataset() const {
  std::vector<DataSample> out;
  for (const Stretch& stretch : stretches_) {
    const std::size_t n = stretch.samples.size();
    if (n < 2) continue;
    const double span = stretch.samples.back().time - stretch.samples.front().time;
    if (span < settings_.min_stretch_s) continue;
    const std::size_t first = out.size();
    out.insert(out.end(), stretch.samples.begin(), stretch.samples.end());
    applyTargets(smoothTargetsAt(stretch.measured, settings_.targets), out.data() + first, n);
  }
  return out;
}

}  // namespace kart
