#include "experiments/compare.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "common/json_file.h"

namespace kart::experiments {
namespace {

/// The paper's simulation study (docs/method.md: the paper's Sec. sim and Tab. RMSE_simulation);
/// its solve times are the real kart's computer (Xeon D-1540, 2 GHz).
struct PaperRow {
  const char* controller;
  double lap_s, rmse_vy, rmse_yaw_rate, solve_ms_mean;
};
constexpr PaperRow kPaper[] = {{"nominal", 26.55, 4.03e-2, 4.89e-2, 10.21},
                               {"gp", 26.80, 2.04e-2, 4.57e-2, 28.53}};

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

/// "+1.23 %" / "-0.50 %": `value` relative to `baseline`.
std::string relative(double value, double baseline) {
  std::ostringstream out;
  out << std::showpos << std::fixed << std::setprecision(2) << 100.0 * (value / baseline - 1.0)
      << " %";
  return out.str();
}

std::string label(const RunSummary& run) {
  std::ostringstream out;
  out << run.controller;
  if (!run.gp_mode.empty()) {
    out << " (" << run.gp_mode << (run.gp_prior == "nominal" ? ", grey box" : "") << ")";
  }
  if (!run.solver.empty()) out << ", " << run.solver;
  return out.str();
}

}  // namespace

double RunSummary::flyingLapMean() const {
  if (lap_times_s.empty()) return 0.0;
  if (lap_times_s.size() == 1) return lap_times_s.front();
  double sum = 0.0;
  for (std::size_t i = 1; i < lap_times_s.size(); ++i) sum += lap_times_s[i];
  return sum / static_cast<double>(lap_times_s.size() - 1);
}

RunSummary loadRunSummary(const std::string& directory) {
  const std::string path = (std::filesystem::path(directory) / "summary.json").string();
  const nlohmann::json doc = readJsonFile(path);
  const JsonFieldReader r(path);
  RunSummary run;
  run.directory = directory;
  run.controller = r.text(r.member(doc, "controller", ""), "controller");
  if (doc.contains("gp_mode")) run.gp_mode = r.text(doc.at("gp_mode"), "gp_mode");
  if (doc.contains("gp_prior")) run.gp_prior = r.text(doc.at("gp_prior"), "gp_prior");
  if (doc.contains("solver")) run.solver = r.text(doc.at("solver"), "solver");
  run.track = r.text(r.member(doc, "track", ""), "track");
  run.laps_requested =
      static_cast<int>(r.number(r.member(doc, "laps_requested", ""), "laps_requested", true));
  const Eigen::VectorXd laps = r.vector(r.member(doc, "lap_times_s", ""), "lap_times_s", -1, true);
  run.lap_times_s.assign(laps.data(), laps.data() + laps.size());
  const nlohmann::json& crashed = r.member(doc, "crashed", "");
  if (!crashed.is_boolean()) r.fail("crashed", "must be true or false");
  run.crashed = crashed.get<bool>();
  run.max_track_violation_m =
      r.number(r.member(doc, "max_track_violation_m", ""), "max_track_violation_m", false);
  const nlohmann::json& rmse = r.member(doc, "one_step_rmse", "");
  run.one_step_rmse_vy = r.number(r.member(rmse, "vy", "one_step_rmse"), "one_step_rmse.vy", false);
  run.one_step_rmse_yaw_rate =
      r.number(r.member(rmse, "yaw_rate", "one_step_rmse"), "one_step_rmse.yaw_rate", false);
  const nlohmann::json& solve = r.member(doc, "solve_ms", "");
  run.solve_ms_mean = r.number(r.member(solve, "mean", "solve_ms"), "solve_ms.mean", false);
  run.solve_ms_p99 = r.number(r.member(solve, "p99", "solve_ms"), "solve_ms.p99", false);
  run.solve_ms_max = r.number(r.member(solve, "max", "solve_ms"), "solve_ms.max", false);
  if (doc.contains("coverage")) {
    const nlohmann::json& coverage = doc.at("coverage");
    run.coverage = r.number(r.member(coverage, "share", "coverage"), "coverage.share", false);
  }
  return run;
}

std::string comparisonMarkdown(const std::vector<RunSummary>& runs) {
  std::ostringstream out;
  const double baseline = runs.empty() ? 0.0 : runs.front().flyingLapMean();
  out << "| run | controller | track | laps | flying lap [s] | vs first | max violation [m] | "
         "one-step RMSE vy [m/s] | yaw rate [rad/s] | solve mean / p99 / max [ms] | coverage |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunSummary& run : runs) {
    const double lap = run.flyingLapMean();
    const bool comparable = baseline > 0.0 && lap > 0.0;
    out << "| " << run.directory << " | " << label(run) << " | " << run.track << " | "
        << run.lap_times_s.size() << "/" << run.laps_requested << (run.crashed ? " (crashed)" : "")
        << " | " << (lap > 0.0 ? fixed(lap, 2) : "-") << " | "
        << (comparable ? relative(lap, baseline) : std::string("-")) << " | "
        << fixed(run.max_track_violation_m, 3) << " | " << fixed(run.one_step_rmse_vy, 4) << " | "
        << fixed(run.one_step_rmse_yaw_rate, 4) << " | " << fixed(run.solve_ms_mean, 1) << " / "
        << fixed(run.solve_ms_p99, 1) << " / " << fixed(run.solve_ms_max, 1) << " | "
        << (run.controller == "gp" ? fixed(run.coverage, 3) : std::string("-")) << " |\n";
  }
  out << "\nThe paper (simulation; solve times on the real kart's Xeon D-1540):\n\n"
      << "| controller | lap [s] | vs nominal | one-step RMSE vy [m/s] | yaw rate [rad/s] | "
         "solve mean [ms] |\n|---|---|---|---|---|---|\n";
  for (const PaperRow& row : kPaper) {
    out << "| " << row.controller << " | " << fixed(row.lap_s, 2) << " | "
        << relative(row.lap_s, kPaper[0].lap_s) << " | " << fixed(row.rmse_vy, 4) << " | "
        << fixed(row.rmse_yaw_rate, 4) << " | " << fixed(row.solve_ms_mean, 2) << " |\n";
  }
  return out.str();
}

nlohmann::json comparisonJson(const std::vector<RunSummary>& runs) {
  nlohmann::json out = {{"runs", nlohmann::json::array()}, {"paper", nlohmann::json::array()}};
  for (const RunSummary& run : runs) {
    out["runs"].push_back(
        {{"directory", run.directory},
         {"controller", run.controller},
         {"gp_mode", run.gp_mode},
         {"coverage", run.coverage},
         {"gp_prior", run.gp_prior},
         {"solver", run.solver},
         {"track", run.track},
         {"laps_completed", run.lap_times_s.size()},
         {"laps_requested", run.laps_requested},
         {"crashed", run.crashed},
         {"flying_lap_mean_s", run.flyingLapMean()},
         {"max_track_violation_m", run.max_track_violation_m},
         {"one_step_rmse",
          {{"vy", run.one_step_rmse_vy}, {"yaw_rate", run.one_step_rmse_yaw_rate}}},
         {"solve_ms",
          {{"mean", run.solve_ms_mean}, {"p99", run.solve_ms_p99}, {"max", run.solve_ms_max}}}});
  }
  for (const PaperRow& row : kPaper) {
    out["paper"].push_back(
        {{"controller", row.controller},
         {"lap_s", row.lap_s},
         {"one_step_rmse", {{"vy", row.rmse_vy}, {"yaw_rate", row.rmse_yaw_rate}}},
         {"solve_ms_mean", row.solve_ms_mean}});
  }
  return out;
}

}  // namespace kart::experiments
