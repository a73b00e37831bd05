#include "sim/tyre.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace kart::sim {

namespace {

/// cos(atan(x)), without the trigonometry.
double cosOfAtan(double x) { return 1.0 / std::sqrt(1.0 + x * x); }

}  // namespace

double MagicFormula::operator()(double x) const {
  const double bx = b * x;
  const double argument = e == 0.0 ? bx : bx - e * (bx - std::atan(bx));
  return d * std::sin(c * std::atan(argument));
}

TyreForce tyreForce(const TyreModel& tyre, double alpha, double kappa, double normal_load) {
  if (!(normal_load > 0.0)) return {};
  const double b_xa = tyre.rbx1 * cosOfAtan(tyre.rbx2 * kappa);
  const double b_yk = tyre.rby1 * cosOfAtan(tyre.rby2 * alpha);
  const double g_xa = cosOfAtan(b_xa * alpha);
  const double g_yk = cosOfAtan(b_yk * kappa);
  return {normal_load * g_xa * tyre.longitudinal(kappa), normal_load * g_yk * tyre.lateral(alpha)};
}

double frictionEllipseUse(const TyreModel& tyre, const TyreForce& force, double normal_load) {
  if (force.longitudinal == 0.0 && force.lateral == 0.0) return 0.0;
  if (!(normal_load > 0.0)) return std::numeric_limits<double>::infinity();
  const double x = force.longitudinal / (tyre.longitudinal.d * normal_load);
  const double y = force.lateral / (tyre.lateral.d * normal_load);
  return x * x + y * y;
}

TyreForce limitToFrictionEllipse(const TyreModel& tyre, const TyreForce& force,
                                 double normal_load) {
  if (!(normal_load > 0.0)) return {};
  const double use = frictionEllipseUse(tyre, force, normal_load);
  if (use <= 1.0) return force;
  const double scale = 1.0 / std::sqrt(use);
  return {force.longitudinal * scale, force.lateral * scale};
}

void relaxSlip(TyreDeflection& deflection, const Relaxation& relaxation, double forward_speed,
               double slip_forward, double slip_lateral, double dt) {
  const double speed = std::abs(forward_speed);
  // d q / dt = source - |v_x| / sigma q, backward Euler in the decay term.
  deflection.longitudinal = (deflection.longitudinal + dt * slip_forward) /
                            (1.0 + dt * speed / relaxation.longitudinal_m);
  deflection.lateral =
      (deflection.lateral - dt * slip_lateral) / (1.0 + dt * speed / relaxation.lateral_m);
  // A patch that slides no longer deflects further: cap the slip it stands for.
  const double max_longitudinal = relaxation.max_slip_ratio * relaxation.longitudinal_m;
  const double max_lateral = std::tan(relaxation.max_slip_angle_rad) * relaxation.lateral_m;
  deflection.longitudinal =
      std::clamp(deflection.longitudinal, -max_longitudinal, max_longitudinal);
  deflection.lateral = std::clamp(deflection.lateral, -max_lateral, max_lateral);
}

double slipAngle(const TyreDeflection& deflection, const Relaxation& relaxation) {
  return std::atan(deflection.lateral / relaxation.lateral_m);
}

double slipRatio(const TyreDeflection& deflection, const Relaxation& relaxation) {
  return deflection.longitudinal / relaxation.longitudinal_m;
}

}  // namespace kart::sim
