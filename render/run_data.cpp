#include "render/run_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/config.h"
#include "common/csv.h"
#include "common/input_error.h"
#include "common/json_file.h"

namespace kart::render {

namespace {

std::string fileIn(const std::string& dir, const char* name) {
  const std::filesystem::path path = std::filesystem::path(dir) / name;
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string(), 0, "", "missing: not a race run (kart race --out DIR)?");
  }
  return path.string();
}

/// Reads the named columns of a CSV file (others may hold text) into their series.
void readColumns(const std::string& path,
                 const std::vector<std::pair<std::string, std::vector<double>*>>& columns) {
  std::vector<std::string> names;
  for (const auto& column : columns) names.push_back(column.first);
  const CsvTable table = readCsvFile(path, names);
  for (const auto& [name, series] : columns) *series = table.column(name);
}

/// Index of the last sample at or before t in a sorted series (0 before the first).
std::size_t indexAt(const std::vector<double>& times, double t) {
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  return it == times.begin() ? 0 : static_cast<std::size_t>(it - times.begin()) - 1;
}

}  // namespace

RunData loadRun(const std::string& dir) {
  RunData run;
  run.dir = dir;
  run.track = loadTrack(fileIn(dir, "track.csv"));
  const CsvTable reference = readCsvFile(fileIn(dir, "reference.csv"));
  const std::vector<double> rx = reference.column("x"), ry = reference.column("y");
  for (std::size_t i = 0; i < rx.size(); ++i) run.reference.push_back({rx[i], ry[i]});
  run.params = loadKartParams(fileIn(dir, "kart.yaml"));

  const std::string summary_path = fileIn(dir, "summary.json");
  const nlohmann::json summary = readJsonFile(summary_path);
  const JsonFieldReader fields(summary_path);
  const std::string track = fields.text(fields.member(summary, "track", ""), "track");
  const std::string controller =
      fields.text(fields.member(summary, "controller", ""), "controller");
  const std::string solver =
      summary.contains("solver") ? fields.text(summary.at("solver"), "solver") : "";
  run.title = track + " - " + controller + (solver.empty() ? "" : ", " + solver);
  run.laps_requested = static_cast<int>(
      fields.number(fields.member(summary, "laps_requested", ""), "laps_requested", true));

  const std::string sim_path = fileIn(dir, "sim_log.csv");
  readColumns(sim_path, {{"t", &run.t},
                         {"true_x", &run.x},
                         {"true_y", &run.y},
                         {"true_yaw", &run.yaw},
                         {"z", &run.z},
                         {"roll", &run.roll},
                         {"pitch", &run.pitch},
                         {"delta", &run.delta},
                         {"true_vx", &run.vx},
                         {"true_vy", &run.vy}});
  if (run.t.size() < 2) throw InputError(sim_path, 0, "t", "fewer than two rows");
  run.distance.assign(run.t.size(), 0.0);
  for (std::size_t i = 1; i < run.yaw.size(); ++i) {
    run.yaw[i] = run.yaw[i - 1] + wrapAngle(run.yaw[i] - run.yaw[i - 1]);  // interpolates
    run.distance[i] = run.distance[i - 1] + run.vx[i] * (run.t[i] - run.t[i - 1]);
  }

  readColumns(fileIn(dir, "log.csv"), {{"t", &run.log_t},
                                       {"progress_m", &run.progress},
                                       {"acc_cmd", &run.acc_cmd},
                                       {"beta_cmd", &run.beta_cmd},
                                       {"tv_cmd", &run.tv_cmd},
                                       {"solve_ms", &run.solve_ms}});
  const double length = run.track->length();
  for (std::size_t i = 1; i < run.progress.size(); ++i) {
    const double lap_line = length * static_cast<double>(run.lap_ends.size() + 1);
    if (run.progress[i - 1] < lap_line && run.progress[i] >= lap_line) {
      const double a = (lap_line - run.progress[i - 1]) / (run.progress[i] - run.progress[i - 1]);
      run.lap_ends.push_back(run.log_t[i - 1] + a * (run.log_t[i] - run.log_t[i - 1]));
    }
  }

  const CsvTable horizon = readCsvFile(fileIn(dir, "horizon.csv"));
  const int c_t = horizon.columnIndex("t"), c_node = horizon.columnIndex("node");
  const int c_x = horizon.columnIndex("x"), c_y = horizon.columnIndex("y");
  const int c_lx = horizon.columnIndex("left_x"), c_ly = horizon.columnIndex("left_y");
  const int c_rx = horizon.columnIndex("right_x"), c_ry = horizon.columnIndex("right_y");
  for (const std::vector<double>& row : horizon.rows) {
    if (row[c_node] == 0.0 || run.plans.empty()) {
      run.plan_t.push_back(row[c_t]);
      run.plans.emplace_back();
    }
    HorizonView& plan = run.plans.back();
    plan.nodes.push_back({row[c_x], row[c_y]});
    plan.left.push_back({row[c_lx], row[c_ly]});
    plan.right.push_back({row[c_rx], row[c_ry]});
  }
  return run;
}

KartPose kartPoseAt(const RunData& run, double t) {
  const std::size_t i = std::min(indexAt(run.t, t), run.t.size() - 2);
  const double a = std::clamp((t - run.t[i]) / (run.t[i + 1] - run.t[i]), 0.0, 1.0);
  const auto lerp = [&](const std::vector<double>& v) { return v[i] + a * (v[i + 1] - v[i]); };
  KartPose pose;
  pose.x = lerp(run.x);
  pose.y = lerp(run.y);
  pose.yaw = lerp(run.yaw);
  pose.z = lerp(run.z);
  pose.roll = lerp(run.roll);
  pose.pitch = lerp(run.pitch);
  pose.steer = lerp(run.delta);
  pose.wheel_spin = lerp(run.distance) / run.params.wheels.radius_rear_m;
  return pose;
}

const HorizonView* planAt(const RunData& run, double t) {
  if (run.plan_t.empty() || t < run.plan_t.front()) return nullptr;
  return &run.plans[indexAt(run.plan_t, t)];
}

HudState hudAt(const RunData& run, double t) {
  HudState s;
  s.title = run.title;
  s.laps = run.laps_requested;
  double lap_start = 0.0;
  s.lap = 1;
  for (std::size_t k = 0; k < run.lap_ends.size() && run.lap_ends[k] <= t; ++k) {
    const double lap_time = run.lap_ends[k] - lap_start;
    s.last_lap_s = lap_time;
    s.best_lap_s = s.best_lap_s < 0.0 ? lap_time : std::min(s.best_lap_s, lap_time);
    lap_start = run.lap_ends[k];
    s.lap = static_cast<int>(k) + 2;
  }
  s.lap = std::min(s.lap, s.laps);
  s.lap_time_s = t - lap_start;
  const std::size_t i = indexAt(run.t, t);
  s.speed_mps = std::hypot(run.vx[i], run.vy[i]);
  s.sideslip_rad = std::abs(run.vx[i]) > 0.5 ? std::atan2(run.vy[i], run.vx[i]) : 0.0;
  if (!run.log_t.empty()) {
    const std::size_t k = indexAt(run.log_t, t);
    s.acc_cmd = run.acc_cmd[k];
    s.steer_cmd = run.beta_cmd[k];
    s.tv_cmd = run.tv_cmd[k];
    s.solve_ms = run.solve_ms[k];
  }
  s.steer_max = run.params.steering.column_max_rad;
  s.tv_max = run.params.drive.max_torque_vectoring_mps2;
  s.acc_max = run.params.drive.max_acceleration_cmd_mps2;
  s.acc_min = -run.params.drive.max_braking_mps2;
  return s;
}

}  // namespace kart::render
