#pragma once
// Comparing races (the paper's Sec. sim): the summaries of several `kart race` runs side
// by side, with the paper's numbers for the nominal and the GP controller beside them.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace kart::experiments {

/// What the comparison reads of one run's summary.json.
struct RunSummary {
  std::string directory;   ///< the run's directory, as given
  std::string controller;  ///< "nominal", "gp" or "informed"
  std::string gp_mode;     ///< "nn" / "sod" for gp runs
  std::string gp_prior;    ///< "zero" / "nominal" (grey box) for gp runs; "" in older summaries
  std::string solver;      ///< "rti" or "ipopt" ("" in summaries from before the RTI)
  std::string track;
  int laps_requested = 0;
  std::vector<double> lap_times_s;
  bool crashed = false;
  double max_track_violation_m = 0.0;
  double one_step_rmse_vy = 0.0;        ///< [m/s]
  double one_step_rmse_yaw_rate = 0.0;  ///< [rad/s]
  double solve_ms_mean = 0.0, solve_ms_p99 = 0.0, solve_ms_max = 0.0;
  /// The gp controller's coverage (RaceOutcome::coverage); 0 for others and older summaries.
  double coverage = 0.0;

  /// The mean of the flying laps (all but the first, the standing start; the first if it
  /// is the only one) [s]; 0 without laps.
  double flyingLapMean() const;
};

/// Reads DIR/summary.json. Throws InputError naming the file and the field at fault.
RunSummary loadRunSummary(const std::string& directory);

/// The comparison as a Markdown table (lap times relative to the first run) and the
/// paper's numbers.
std::string comparisonMarkdown(const std::vector<RunSummary>& runs);

/// The comparison as JSON: one object per run, plus "paper".
nlohmann::json comparisonJson(const std::vector<RunSummary>& runs);

}  // namespace kart::experiments
