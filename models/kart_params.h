#pragma once
// The kart's parameters: one immutable struct read from one YAML file (models/kart.yaml),
// shared by the simulator and the nominal model. Defaults are the published figures of the
// paper's kart, a RiMO SiNUS iON (ETH IDSC's public go-kart software, github
// idsc-frazzoli/retina; the file of each figure is named in its comment).

#include <string>
#include <vector>

#include "common/range.h"

namespace kart {

/// Rigid body and geometry.
struct ChassisParams {
  double mass_kg = 186.0;            ///< kart + driver + computer (RimoSinusIonModel.java)
  double yaw_inertia_kgm2 = 20.0;    ///< about the vertical axis (RimoSinusIonModel.java)
  double cog_to_front_m = 0.73;      ///< l_f (ChassisGeometry.java, modelDx.m)
  double cog_to_rear_m = 0.46;       ///< l_r (ChassisGeometry.java, modelDx.m)
  double half_track_front_m = 0.48;  ///< (RimoAxleConstants.java)
  double half_track_rear_m = 0.54;   ///< w_r (RimoAxleConstants.java)
  double cog_height_m = 0.25;        ///< h
  double footprint_front_m = 0.95;   ///< CoG to the front of the kart (estimate)
  double footprint_rear_m = 0.70;    ///< CoG to the rear of the kart (estimate)
  double half_width_m = 0.65;        ///< half the width over the rear tyres (estimate)

  template <class Visitor>
  void visit(Visitor& v) {
    v("mass_kg", mass_kg, "kart + driver + computer [kg] (RimoSinusIonModel.java)",
      Range{10, 2000});
    v("yaw_inertia_kgm2", yaw_inertia_kgm2, "yaw inertia Iz [kg m^2] (RimoSinusIonModel.java)",
      Range::above(0, 1e4));
    v("cog_to_front_m", cog_to_front_m, "l_f [m] (ChassisGeometry.java)", Range::above(0, 10));
    v("cog_to_rear_m", cog_to_rear_m, "l_r [m] (ChassisGeometry.java)", Range::above(0, 10));
    v("half_track_front_m", half_track_front_m, "[m] (RimoAxleConstants.java)", Range::above(0, 5));
    v("half_track_rear_m", half_track_rear_m, "w_r [m] (RimoAxleConstants.java)",
      Range::above(0, 5));
    v("cog_height_m", cog_height_m, "h [m]", Range::above(0, 5));
    v("footprint_front_m", footprint_front_m, "CoG to the front of the footprint [m] (estimate)",
      Range::above(0, 10));
    v("footprint_rear_m", footprint_rear_m, "CoG to the rear of the footprint [m] (estimate)",
      Range::above(0, 10));
    v("half_width_m", half_width_m, "half the kart's width [m] (estimate)", Range::above(0, 5));
  }
};

/// Magic Formula coefficients of one axle, mass-normalised: the force per unit of the mass
/// the axle carries is D sin(C atan(B a - E (B a - atan(B a)))) [m/s^2] at slip a.
struct PacejkaParams {
  double b = 9.0;  ///< stiffness factor B [-]
  double c = 1.0;  ///< shape factor C [-]
  double d = 7.8;  ///< peak D [m/s^2]
  double e = 0.0;  ///< curvature factor E [-] (not published; 0 gives the simplified formula)

  template <class Visitor>
  void visit(Visitor& v) {
    v("b", b, "stiffness factor B [-]", Range::above(0, 100));
    v("c", c, "shape factor C [-]", Range::above(0, 10));
    v("d", d, "peak D [m/s^2], mass-normalised", Range::above(0, 100));
    v("e", e, "curvature factor E [-]", Range{-10, 1});
  }
};

/// Steer-by-wire column and its map to the front wheel.
struct SteeringParams {
  double map_linear = 0.94;       ///< delta = map_linear beta + map_cubic beta^3 (MPC config)
  double map_cubic = -0.63;       ///< [1/rad^2]
  double column_max_rad = 0.5;    ///< |beta| at most [rad] (MPC config)
  double wheel_max_rad = 0.4363;  ///< wheel angle cap, 25 deg (Java model)

  template <class Visitor>
  void visit(Visitor& v) {
    v("map_linear", map_linear, "delta = map_linear beta + map_cubic beta^3 (MPC config)",
      Range::above(0, 10));
    v("map_cubic", map_cubic, "[1/rad^2]", Range{-10, 10});
    v("column_max_rad", column_max_rad, "|beta| at most [rad] (MPC config)", Range::above(0, 1.6));
    v("wheel_max_rad", wheel_max_rad, "front wheel angle cap [rad], 25 deg (Java model)",
      Range::above(0, 1.6));
  }
};

/// Rear motors, brakes and torque vectoring.
struct DriveParams {
  /// a_max(v) = c0 + c1 v + c2 v^2 + c3 v^3 [m/s^2], v in m/s (casadiGetMaxAcc.m).
  std::vector<double> max_acceleration_coefficients = {1.917, -0.0114, -0.0151, 0.00239};
  double motor_power_w = 2800.0;           ///< per rear motor (doc/gokart_hardware.md)
  double motor_torque_nm = 95.0;           ///< per rear wheel (doc/gokart_hardware.md)
  double max_braking_mps2 = 4.2;           ///< strongest deceleration commanded (paper's bound)
  double max_acceleration_cmd_mps2 = 2.0;  ///< largest acc_cmd (paper's bound)
  double max_torque_vectoring_mps2 = 1.7;  ///< |tv| at most (torqueveccap.m)
  double brake_front_share = 0.35;  ///< share of the friction-brake force at the front (estimate)

  template <class Visitor>
  void visit(Visitor& v) {
    v("max_acceleration_coefficients", max_acceleration_coefficients,
      "a_max(v) = c0 + c1 v + c2 v^2 + c3 v^3 [m/s^2] (casadiGetMaxAcc.m)", Range{-1e3, 1e3});
    v("motor_power_w", motor_power_w, "per rear motor [W] (doc/gokart_hardware.md)",
      Range::above(0, 1e6));
    v("motor_torque_nm", motor_torque_nm, "per rear wheel [N m] (doc/gokart_hardware.md)",
      Range::above(0, 1e4));
    v("max_braking_mps2", max_braking_mps2, "strongest commanded deceleration [m/s^2]",
      Range::above(0, 50));
    v("max_acceleration_cmd_mps2", max_acceleration_cmd_mps2, "largest acc_cmd [m/s^2]",
      Range::above(0, 50));
    v("max_torque_vectoring_mps2", max_torque_vectoring_mps2, "|tv| at most [m/s^2]",
      Range::above(0, 50));
    v("brake_front_share", brake_front_share, "front share of the friction-brake force [-]",
      Range{0, 1});
  }
};

/// Wheels.
struct WheelParams {
  double radius_front_m = 0.115;
  double radius_rear_m = 0.12;

  template <class Visitor>
  void visit(Visitor& v) {
    v("radius_front_m", radius_front_m, "[m]", Range::above(0, 2));
    v("radius_rear_m", radius_rear_m, "[m]", Range::above(0, 2));
  }
};

/// Everything about one kart.
struct KartParams {
  ChassisParams chassis;
  WheelParams wheels;
  PacejkaParams tyre_front;                     ///< MPCLudicConfig.java
  PacejkaParams tyre_rear{5.2, 1.1, 7.3, 0.0};  ///< MPCLudicConfig.java
  SteeringParams steering;
  DriveParams drive;

  template <class Visitor>
  void visit(Visitor& v) {
    v("chassis", chassis, "");
    v("wheels", wheels, "");
    v("tyre_front", tyre_front, "front axle, MPC set (MPCLudicConfig.java)");
    v("tyre_rear", tyre_rear, "rear axle, MPC set (MPCLudicConfig.java)");
    v("steering", steering, "");
    v("drive", drive, "");
  }

  /// Wheelbase L = l_f + l_r [m].
  double wheelbase() const { return chassis.cog_to_front_m + chassis.cog_to_rear_m; }
};

/// Loads a kart parameter file; fields absent keep their defaults. Throws InputError for
/// unknown keys, bad values, and physically impossible ones (non-positive mass, ...).
KartParams loadKartParams(const std::string& path);

/// Checks that `params` is physically possible; throws InputError naming the field (and
/// `source`) if not.
void validateKartParams(const KartParams& params, const std::string& source);

/// Front wheel angle delta [rad] for column angle beta [rad]: the kart's steering map
/// 0.94 beta - 0.63 beta^3.
double wheelAngleOfColumn(const SteeringParams& steering, double beta);

/// The largest forward acceleration [m/s^2] at speed v [m/s]: the published fit a_max(v),
/// bounded by the two motors' power 2 P / (m v) (the cubic fit rises again above ~4.6 m/s,
/// past the range it was fitted on). v < 0 reads as 0; never negative.
double maxForwardAcceleration(const KartParams& params, double v);

}  // namespace kart
