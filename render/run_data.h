#pragma once
// A race run read back for drawing (`kart race --out DIR`): the plant's 100 Hz truth
// (sim_log.csv), the controller's 20 Hz log (log.csv), its plans (horizon.csv), what it
// raced on (track.csv, reference.csv, kart.yaml) and its labels (summary.json). Every
// missing file or column is an InputError naming it.

#include <optional>
#include <string>
#include <vector>

#include "models/kart_params.h"
#include "render/hud.h"
#include "render/scene.h"
#include "tracks/track.h"

namespace kart::render {

/// The columns of a run the renderer reads, as time series.
struct RunData {
  std::string dir;
  std::optional<Track> track;
  std::vector<Point2> reference;
  KartParams params;
  std::string title;  ///< "track - controller, solver"
  int laps_requested = 1;

  // The plant's truth (sim_log.csv, 100 Hz).
  std::vector<double> t, x, y, yaw, z, roll, pitch, delta, vx, vy;
  std::vector<double> distance;  ///< travelled, the integral of vx [m] (rolls the wheels)
  // The controller (log.csv, 20 Hz): commands, progress and solve times.
  std::vector<double> log_t, progress, acc_cmd, beta_cmd, tv_cmd, solve_ms;
  // The plans (horizon.csv): one per control step that solved.
  std::vector<double> plan_t;
  std::vector<HorizonView> plans;
  /// Times at which lap k (1-based) ended: where the progress passed k track lengths.
  std::vector<double> lap_ends;

  /// The time the run covers [s].
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

/// Reads the run in `dir`. Throws InputError (file, column) for anything missing.
RunData loadRun(const std::string& dir);

/// The kart at time `t` [s]: the truth interpolated linearly (yaw unwrapped), and the
/// wheels' rolling angle from the distance travelled.
KartPose kartPoseAt(const RunData& run, double t);
/// The latest plan at or before `t`, or null before the first.
const HorizonView* planAt(const RunData& run, double t);
/// The HUD at `t`: lap and lap times, speed and sideslip from the truth, the commands and
/// the solve time of the control step in force.
HudState hudAt(const RunData& run, double t);

}  // namespace kart::render
