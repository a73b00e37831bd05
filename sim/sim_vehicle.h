#pragma once
// The simulator behind the vehicle interface: the Bullet plant, its sensors, the
// safe-command rule and the run's status, with a log of what happened at a fixed rate.
// A controller runs against it exactly as against the real kart.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "controller/vehicle_interface.h"
#include "sim/kart_plant.h"
#include "sim/sensors.h"
#include "sim/sim_config.h"
#include "tracks/track.h"

namespace kart::sim {

/// How a simulated run stands. Anything but kRunning ends it: time no longer advances.
enum class SimStatus : std::uint8_t {
  kRunning,
  kDiverged,    ///< the physics blew up: NaN or infinity, or a speed or height no kart has
  kRolledOver,  ///< the chassis tilted beyond the termination limit
  kOffTrack,    ///< the CoG left the track's edge by more than the margin
};

/// The status as a word for logs and summaries ("running", "diverged", ...).
std::string_view toString(SimStatus status);

/// How the commands sent were treated (see safeCommand).
struct CommandCounts {
  long accepted = 0;
  long clamped = 0;
  long rejected = 0;
};

/// One row of the sim log: the command in force, what the sensors reported and the truth.
struct SimLogRow {
  Command command;
  Observation measured;
  PlantState truth;
  int plant_phase = 0;  ///< the mismatch phase in force (mismatchPhaseAt)
};

/// The simulated kart.
class SimVehicle final : public VehicleInterface {
 public:
  /// A plant of `nominal` with `config` (mismatch included) at `start`. With a `track` (not
  /// owned; must outlive this), leaving its edges ends the run.
  SimVehicle(const KartParams& nominal, const SimConfig& config, const StartState& start,
             const Track* track = nullptr);

  Observation read() override;
  void send(const Command& command) override;
  double time() const override;
  /// Steps the physics until the clock reaches `t`, or the run ends.
  void waitUntil(double t) override;

  SimStatus status() const { return status_; }
  /// When the status left kRunning [s] (the end time if it never did).
  double statusTime() const { return status_time_; }
  const PlantState& truth() const { return plant_.state(); }
  const KartPlant& plant() const { return plant_; }
  const CommandCounts& commandCounts() const { return counts_; }
  /// The command in force.
  const Command& command() const { return command_; }
  /// The phase of config.mismatch_schedule the plant is in (0: config.mismatch), which the
  /// vehicle applies as the clock passes each phase's from_s (and through its ramp).
  int plantPhase() const { return phase_; }
  /// The log rows so far (at config.log_rate_hz; the first row is the start).
  const std::vector<SimLogRow>& log() const { return log_; }

 private:
  void stepOnce();
  /// Applies the mismatch schedule at the current time.
  void followSchedule();
  void checkStatus();

  SimConfig config_;
  KartPlant plant_;
  SensorSuite sensors_;
  const Track* track_;
  CommandLimits limits_;
  Command command_;
  CommandCounts counts_;
  SimStatus status_ = SimStatus::kRunning;
  double status_time_ = 0.0;
  long step_ = 0;
  int phase_ = 0;
  bool ramping_ = false;  ///< the last phase applied was within its ramp
  long log_period_steps_ = 0;
  long check_period_steps_ = 1;
  std::optional<double> track_s_;
  std::vector<SimLogRow> log_;
};

/// Writes a sim log as CSV (atomically): one row per entry, with the columns of
/// simLogColumns(). Throws std::runtime_error if the file cannot be written.
void writeSimLog(const std::string& path, const std::vector<SimLogRow>& rows);

/// The sim log's column names, in order.
const std::vector<std::string>& simLogColumns();

}  // namespace kart::sim
