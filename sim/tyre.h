#pragma once
// The plant's tyre: Pacejka's Magic Formula for lateral and longitudinal force with MF 5.2
// combined-slip weighting, and first-order relaxation of slip so that slip angle and slip
// ratio stay defined from standstill up. Pure functions of the contact state; no Bullet.
//
// Sign conventions (wheel frame: x along the wheel's heading, y to its left, on the ground):
// slip angle alpha > 0 when the contact patch slides to the right, giving a force to the
// left; slip ratio kappa > 0 when the wheel turns faster than it rolls, giving a force
// forward.

namespace kart::sim {

/// One Magic Formula curve y(x) = D sin(C atan(B x - E (B x - atan(B x)))), with D a
/// friction coefficient (force per unit normal load).
struct MagicFormula {
  double b = 10.0;  ///< stiffness factor [-]
  double c = 1.3;   ///< shape factor [-]
  double d = 1.0;   ///< peak friction coefficient [-]
  double e = 0.0;   ///< curvature factor [-], <= 1

  /// y(x), the force per unit normal load [-].
  double operator()(double x) const;
  /// The slope dy/dx at x = 0: B C D.
  double slopeAtZero() const { return b * c * d; }
};

/// A wheel's tyre: pure-slip curves and the combined-slip weighting.
struct TyreModel {
  MagicFormula lateral;       ///< in slip angle [rad]
  MagicFormula longitudinal;  ///< in slip ratio [-]
  double rbx1 = 13.0;         ///< G_xa = cos(atan(B_xa alpha)), B_xa = rbx1 cos(atan(rbx2 kappa))
  double rbx2 = 9.7;
  double rby1 = 10.6;  ///< G_yk = cos(atan(B_yk kappa)), B_yk = rby1 cos(atan(rby2 alpha))
  double rby2 = 7.8;
};

/// Contact forces of one tyre [N], in the wheel frame.
struct TyreForce {
  double longitudinal = 0.0;
  double lateral = 0.0;
};

/// The forces for slip angle `alpha` [rad], slip ratio `kappa` [-] and normal load
/// `normal_load` [N] (>= 0): the pure-slip forces weighted by G_xa and G_yk.
TyreForce tyreForce(const TyreModel& tyre, double alpha, double kappa, double normal_load);

/// `force` scaled down, direction kept, onto the friction ellipse of `tyre` at `normal_load`
/// [N] if it lies outside: (Fx / (Dx Fz))^2 + (Fy / (Dy Fz))^2 <= 1, the most a tyre can
/// transmit (D the pure-slip peaks). The MF 5.2 weighting alone exceeds it slightly at large
/// combined slip; the plant's low-speed patch damping added to it, by much more.
TyreForce limitToFrictionEllipse(const TyreModel& tyre, const TyreForce& force, double normal_load);

/// (Fx / (Dx Fz))^2 + (Fy / (Dy Fz))^2 of `force`: at most 1 on or inside the ellipse
/// (0 for no load and no force, infinity for a force without load).
double frictionEllipseUse(const TyreModel& tyre, const TyreForce& force, double normal_load);

/// The contact patch's deflection states: their ratio to the relaxation lengths is the
/// transient slip (tan alpha = lateral / sigma_y, kappa = longitudinal / sigma_x).
struct TyreDeflection {
  double longitudinal = 0.0;  ///< [m]
  double lateral = 0.0;       ///< [m], positive when the patch sits left of the rim
};

/// Relaxation lengths and the slip caps that keep a sliding patch bounded.
struct Relaxation {
  double lateral_m = 0.25;
  double longitudinal_m = 0.10;
  double max_slip_angle_rad = 1.4;
  double max_slip_ratio = 1.0;
};

/// Advances the deflections over `dt` [s] given the wheel's forward speed `forward_speed`
/// [m/s] and the slip velocities of the patch: `slip_forward` = omega r - v_x and
/// `slip_lateral` = the patch's lateral velocity v_y [m/s]. The decay is integrated
/// implicitly (stable at any speed). In steady state kappa = slip_forward / |v_x| and
/// alpha = -atan(v_y / |v_x|).
void relaxSlip(TyreDeflection& deflection, const Relaxation& relaxation, double forward_speed,
               double slip_forward, double slip_lateral, double dt);

/// Slip angle [rad] of a deflection state.
double slipAngle(const TyreDeflection& deflection, const Relaxation& relaxation);
/// Slip ratio [-] of a deflection state.
double slipRatio(const TyreDeflection& deflection, const Relaxation& relaxation);

}  // namespace kart::sim
