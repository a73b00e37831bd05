#pragma once
// The settings of the OCP (controller/ocp.h): its horizon and grid, integrator, cost
// weights and bounds, as a config (common/config.h).

#include <string>
#include <vector>

#include "common/range.h"

namespace kart {

/// The paper's weights. Stage h_j = [d acc, d tv, d steer, eta], terminal
/// h_N = [t, e_psi - e_psi_ref, e_y - e_y_ref].
struct OcpWeights {
  double d_acc = 2e-3;
  double d_tv = 5e-2;
  double d_steer = 1e-2;
  double slack = 5e1;
  /// On vy^2 at every stage node: not in the paper (0 there). It keeps the plan out of the
  /// power slides the nominal model believes in and the plant does not survive
  /// (docs/controller.md).
  double lateral_velocity = 0.5;
  /// On tv^2 at every stage node: not in the paper (0 there). With only its rate penalised,
  /// torque vectoring is a direction the cost barely sees beside the steering
  /// (docs/controller.md).
  double torque_vectoring = 0.0;
  /// On the rear axle's grip excess (RearGrip) at every node j = 1..N-1, per metre of
  /// horizon: not in the paper. The soft form of a friction-ellipse constraint in which
  /// braking and cornering share the rear tyres (docs/controller.md). 0: off, the default.
  double rear_grip = 0.0;
  double terminal_time = 1e-1;
  double terminal_heading = 1e3;
  double terminal_offset = 1e2;

  template <class Visitor>
  void visit(Visitor& v) {
    v("d_acc", d_acc, "W on d acc_cmd / dt", Range{0, 1e8});
    v("d_tv", d_tv, "W on d tv / dt", Range{0, 1e8});
    v("d_steer", d_steer, "W on d steer / dt", Range{0, 1e8});
    v("slack", slack, "W on eta", Range{0, 1e8});
    v("lateral_velocity", lateral_velocity, "W on vy (ours; 0 is the paper's cost)", Range{0, 1e8});
    v("torque_vectoring", torque_vectoring, "W on tv (ours; 0 is the paper's cost)", Range{0, 1e8});
    v("rear_grip", rear_grip,
      "W on the rear axle's grip excess [1/(m (m/s^2)^2)] (ours; 0 is the paper's cost)",
      Range{0, 1e8});
    v("terminal_time", terminal_time, "W_N on t", Range{0, 1e8});
    v("terminal_heading", terminal_heading, "W_N on e_psi - e_psi_ref", Range{0, 1e8});
    v("terminal_offset", terminal_offset, "W_N on e_y - e_y_ref", Range{0, 1e8});
  }
};

/// The paper's bounds, with the kart's steering column where it is tighter (|beta| <= 0.5
/// rad is the column's range; the paper's +-pi/2 is a generic bound).
struct OcpBounds {
  double vx_min = 2.5, vx_max = 15.0;  ///< [m/s]; vx_min keeps s_dot away from 0
  /// |vy| [m/s]: not in the paper. Without it the OCP plans power slides through the
  /// hairpins (vy -5 m/s at 12 m/s) that the nominal model's rear tyre (C = 1.1, still
  /// rising at 60 deg of slip) believes in and the plant, whose inner rear wheel spins up,
  /// does not survive.
  double vy_max = 3.0;
  double heading_max = 1.5707963267948966;                    ///< |e_psi| [rad]
  double acc_min = -4.2, acc_max = 2.0;                       ///< [m/s^2]
  double steer_max = 0.5;                                     ///< |beta| [rad], the kart's column
  double tv_max = 1.7;                                        ///< |tv| [m/s^2]
  double d_acc_max = 1e3, d_tv_max = 1e2, d_steer_max = 1e1;  ///< rates [1/s]
  double slack_max = 5.0;                                     ///< |eta| [m]
  double track_margin_m = 0.5;  ///< the track bounds are shrunk by this beyond the half width
  /// The share of the rear axle's peak grip a plan may use free of cost (RearGrip::use).
  double rear_grip_use = 0.9;

  template <class Visitor>
  void visit(Visitor& v) {
    v("vx_min", vx_min, "[m/s]", Range::above(0, 50));
    v("vx_max", vx_max, "[m/s]", Range::above(0, 50));
    v("vy_max", vy_max, "|vy| [m/s] (ours: keeps plans out of slides the model cannot judge)",
      Range::above(0, 20));
    v("heading_max", heading_max, "|e_psi| [rad]", Range::above(0, 3.15));
    v("acc_min", acc_min, "[m/s^2]", Range{-50, 0});
    v("acc_max", acc_max, "[m/s^2]", Range{0, 50});
    v("steer_max", steer_max, "|beta| [rad]: the kart's column range (paper: pi/2)",
      Range::above(0, 1.6));
    v("tv_max", tv_max, "|tv| [m/s^2]", Range::above(0, 50));
    v("d_acc_max", d_acc_max, "|d acc_cmd / dt| [m/s^3]", Range::above(0, 1e4));
    v("d_tv_max", d_tv_max, "|d tv / dt| [m/s^3]", Range::above(0, 1e4));
    v("d_steer_max", d_steer_max, "|d steer / dt| [rad/s]", Range::above(0, 1e4));
    v("slack_max", slack_max, "|eta| [m]", Range{0, 100});
    v("track_margin_m", track_margin_m, "track bounds shrunk by this beyond the half width [m]",
      Range{0, 100});
    v("rear_grip_use", rear_grip_use, "share of the rear axle's peak grip a plan may use free",
      Range::above(0, 10));
  }
};

/// The most shooting intervals an OCP may have (a grid's nodes, uniform_intervals), which
/// bounds a solve's time and memory.
inline constexpr int kMaxOcpIntervals = 500;

/// The horizon, its grid, the integrator and the cost and bounds.
struct OcpSettings {
  double base_step_m = 0.3;  ///< length of one base step [m]
  /// Shooting nodes as base-step indices (the paper's G); node 0 is the start. Ignored when
  /// `uniform_intervals` > 0.
  std::vector<double> grid = {1,  2,  3,  4,  5,  6,  8,  10, 12, 14, 16, 18, 20, 23, 26, 29, 32,
                              35, 38, 41, 44, 47, 50, 53, 56, 59, 62, 65, 68, 71, 74, 77, 80};
  int uniform_intervals = 0;    ///< > 0: that many equal intervals over the same horizon
  int horizon_base_steps = 80;  ///< N: the horizon in base steps (for uniform grids)
  /// RK4 steps per shooting interval; 0: as many as make steps of at most rk4_step_m.
  int rk4_steps_per_interval = 0;
  /// The longest RK4 step [m] when rk4_steps_per_interval is 0. The nominal model's lateral
  /// modes are stiff in s at low speed (eigenvalue about -185 / vx^2 per metre): one step
  /// over a 0.9 m interval leaves RK4's stability region below ~8 m/s, 0.075 m keeps it
  /// above vx_min.
  double rk4_step_m = 0.075;
  /// > 0 (and rk4_steps_per_interval 0): before each solve (Ocp::prepare) every interval's
  /// step grows to this times the square of the initial guess's slowest speed on it [m per
  /// (m/s)^2], never below rk4_step_m. The stiff modes scale as 1 / vx^2, so 1/185 = 0.0054
  /// keeps h |lambda| <= 1, where RK4 damps them within 2 % of the exact decay (the laps
  /// raced with it: docs/controller.md). 0: rk4_step_m everywhere.
  double rk4_step_per_speed_squared = 1.0 / 185.0;
  OcpWeights weights;
  OcpBounds bounds;

  template <class Visitor>
  void visit(Visitor& v) {
    v("base_step_m", base_step_m, "one base step [m]", Range{0.01, 10});
    v("grid", grid, "shooting nodes as increasing base-step indices (the paper's G)",
      Range{1, 2000});
    v("uniform_intervals", uniform_intervals, "> 0: equal intervals instead of the grid",
      Range{0, kMaxOcpIntervals});
    v("horizon_base_steps", horizon_base_steps, "horizon in base steps for uniform grids",
      Range{1, 2000});
    v("rk4_steps_per_interval", rk4_steps_per_interval,
      "RK4 steps per shooting interval (the paper: 1); 0: steps of at most rk4_step_m",
      Range{0, 100});
    v("rk4_step_m", rk4_step_m, "longest RK4 step when rk4_steps_per_interval is 0 [m]",
      Range{0.01, 10});
    v("rk4_step_per_speed_squared", rk4_step_per_speed_squared,
      "> 0: steps grow with the guess's speed^2 times this before each solve [m s^2/m^2]",
      Range{0, 1});
    v("weights", weights, "");
    v("bounds", bounds, "");
  }
};

/// Throws InputError (naming `source` and the field) if the settings make no OCP.
void validateOcpSettings(const OcpSettings& settings, const std::string& source);

}  // namespace kart
