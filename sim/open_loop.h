#pragma once
// Open-loop manoeuvres: a schedule of commands read from CSV (`t,acc_cmd,beta,tv`, each row
// holding from its time until the next row's) played against a vehicle. The usual
// vehicle-dynamics tests (step steer, ramp steer, straight-line acceleration) are such
// schedules.

#include <string>
#include <vector>

#include "common/csv.h"
#include "common/range.h"
#include "controller/vehicle_interface.h"

namespace kart::sim {

/// The times a schedule may hold [s]: up to an hour of simulated driving (its cost is in
/// docs/reliability.md).
inline constexpr Range kScheduleTimeRange{0, 3600};

/// One command and the time it starts to hold.
struct TimedCommand {
  double time = 0.0;  ///< [s], >= 0
  Command command;
};

/// Commands in increasing time; the run lasts until the last row's time.
struct CommandSchedule {
  std::vector<TimedCommand> rows;
  /// The last row's time [s].
  double duration() const { return rows.empty() ? 0.0 : rows.back().time; }
};

/// Reads a schedule from a parsed CSV with the columns t, acc_cmd, beta, tv (in any order,
/// others ignored). Throws InputError naming the file, line and column for a missing column,
/// a time that does not increase or is negative, or an empty table. Values out of the
/// actuator range are allowed (the vehicle clamps them and counts it).
CommandSchedule scheduleFromCsv(const CsvTable& table);

/// Loads a schedule file; see scheduleFromCsv.
CommandSchedule loadSchedule(const std::string& path);

/// Plays the schedule: sends each row's command at its time and waits until the next one's,
/// until the last row's time (or until the vehicle's clock stops advancing).
void playSchedule(VehicleInterface& vehicle, const CommandSchedule& schedule);

}  // namespace kart::sim
