#include "sim/open_loop.h"

#include <cmath>

#include "common/input_error.h"
#include "common/interrupt.h"

namespace kart::sim {

CommandSchedule scheduleFromCsv(const CsvTable& table) {
  const int t = table.columnIndex("t");
  const int acc = table.columnIndex("acc_cmd");
  const int beta = table.columnIndex("beta");
  const int tv = table.columnIndex("tv");
  if (table.rows.empty()) throw InputError(table.source, 0, "", "no command rows");
  CommandSchedule schedule;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    const int line = table.lines[i];
    TimedCommand timed{row[t], {row[acc], row[beta], row[tv]}};
    if (!kScheduleTimeRange.contains(timed.time)) {
      throw InputError(table.source, line, "t", kScheduleTimeRange.refusal(timed.time));
    }
    if (!schedule.rows.empty() && !(timed.time > schedule.rows.back().time)) {
      throw InputError(table.source, line, "t", "times must increase row by row");
    }
    schedule.rows.push_back(timed);
  }
  return schedule;
}

CommandSchedule loadSchedule(const std::string& path) { return scheduleFromCsv(readCsvFile(path)); }

void playSchedule(VehicleInterface& vehicle, const CommandSchedule& schedule) {
  for (std::size_t i = 0; i < schedule.rows.size(); ++i) {
    throwIfInterrupted();
    vehicle.waitUntil(schedule.rows[i].time);
    vehicle.send(schedule.rows[i].command);
  }
}

}  // namespace kart::sim
