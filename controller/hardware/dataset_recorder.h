#pragma once
// The real kart's data set: kart_node records, at the control rate, the observations the
// supervisor accepted with the commands in force, and at the end turns them into the data
// set `kart train` reads (models/dataset.h), through the same sensor pipeline as `kart
// collect`. The workflow on the kart: drive by hand with the node recording, train, deploy
// (docs/hardware.md).

#include <optional>
#include <vector>

#include "controller/hardware/safety_supervisor.h"
#include "controller/vehicle_interface.h"
#include "models/dataset.h"
#include "tracks/lap_counter.h"
#include "tracks/track.h"

namespace kart {

/// How observations become a data set.
struct RecorderSettings {
  TargetSmoothing targets;  ///< the sensor pipeline (as `kart collect`'s)
  /// A gap between observations longer than this many control periods (a pause of the state
  /// estimate, a rejected message) ends a stretch; the smoother runs on each stretch alone.
  double max_gap_periods = 1.5;
  double min_stretch_s = 2.0;      ///< shorter stretches are dropped [s]
  double min_speed_m_per_s = 1.0;  ///< slower samples (standing, pushing) end a stretch [m/s]

  template <class Visitor>
  void visit(Visitor& v) {
    targets.visit(v);  // vy_smoother, yaw_rate_smoother at this level
    v("max_gap_periods", max_gap_periods, "a longer gap between observations ends a stretch",
      Range::above(0, 1000));
    v("min_stretch_s", min_stretch_s, "shorter stretches are dropped [s]", Range{0, 3600});
    v("min_speed_m_per_s", min_speed_m_per_s, "slower samples end a stretch [m/s]", Range{0, 100});
  }
};

/// Throws InputError naming `source` for a bad setting.
void validateRecorderSettings(const RecorderSettings& settings, const std::string& source);

/// Collects samples on the control grid and smooths them into the data set.
class DatasetRecorder {
 public:
  /// Holds a reference to `track`, which must outlive it. `period_s`: the control period.
  DatasetRecorder(const Track& track, double period_s, const RecorderSettings& settings);

  /// Adds an observation the supervisor accepted, with the commands in force while it was
  /// measured (the last ones sent, or heard from the driver).
  void add(const Observation& observation, const Command& in_force);
  /// Ends the current stretch (a rejected observation).
  void interrupt();
  /// One control step's outcome: a newly accepted `observation` with the commands in force
  /// is added; a repeat (kNotNewer) changes nothing; anything else (a rejected message, or
  /// no command known) ends the stretch.
  void offer(ObservationVerdict verdict, const std::optional<Observation>& observation,
             const std::optional<Command>& in_force);

  /// The data set: each stretch through the sensor pipeline (on the samples' own times),
  /// stretches shorter than min_stretch_s dropped. Targets need the whole stretch, so this
  /// runs after the recording (the node calls it at shutdown).
  std::vector<DataSample> dataset() const;

  /// Stretches so far, and samples in them.
  int stretches() const { return static_cast<int>(stretches_.size()); }
  int samples() const;

 private:
  struct Stretch {
    std::vector<DataSample> samples;
    SampledSignals measured;
  };

  const Track& track_;
  double period_s_;
  RecorderSettings settings_;
  LapCounter laps_;
  std::vector<Stretch> stretches_;
  bool open_ = false;  ///< the last stretch takes the next sample
};

}  // namespace kart
