#include "controller/rk4.h"

namespace kart {

StateVector integrateRk4(const SpatialDynamics& dynamics, double s0, double length, int steps,
                         const StateVector& x, const InputVector& u, StateJacobian* a,
                         InputJacobian* b) {
  const double h = length / steps;
  StateVector state = x;
  // The track's curvature once per distinct arc length: a step's midpoint serves its second
  // and third stages, its end the next step's start.
  ArcPoint start = dynamics.at(s0);
  if (a == nullptr || b == nullptr) {
    for (int i = 0; i < steps; ++i) {
      const ArcPoint middle = dynamics.at(s0 + (i + 0.5) * h);
      const ArcPoint end = dynamics.at(s0 + (i + 1) * h);
      const StateVector k1 = dynamics.derivative(start, state, u);
      const StateVector k2 = dynamics.derivative(middle, state + 0.5 * h * k1, u);
      const StateVector k3 = dynamics.derivative(middle, state + 0.5 * h * k2, u);
      const StateVector k4 = dynamics.derivative(end, state + h * k3, u);
      state += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      start = end;
    }
    return state;
  }
  // Forward sensitivities, transposed (SpatialDynamics::Sensitivity): W' = [dx/dx0, dx/du0],
  // each stage's K = f_x W_stage + [0, f_u] from the dynamics' structured product.
  using Sensitivity = SpatialDynamics::Sensitivity;
  Sensitivity w = Sensitivity::Zero();
  w.topRows<kStateSize>().setIdentity();
  Sensitivity k1_w, k2_w, k3_w, k4_w, stage_w;
  for (int i = 0; i < steps; ++i) {
    const ArcPoint middle = dynamics.at(s0 + (i + 0.5) * h);
    const ArcPoint end = dynamics.at(s0 + (i + 1) * h);
    const StateVector k1 = dynamics.derivativeAlong(start, state, u, w, k1_w);
    stage_w = w + 0.5 * h * k1_w;
    const StateVector k2 = dynamics.derivativeAlong(middle, state + 0.5 * h * k1, u, stage_w, k2_w);
    stage_w = w + 0.5 * h * k2_w;
    const StateVector k3 = dynamics.derivativeAlong(middle, state + 0.5 * h * k2, u, stage_w, k3_w);
    stage_w = w + h * k3_w;
    const StateVector k4 = dynamics.derivativeAlong(end, state + h * k3, u, stage_w, k4_w);
    state += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    w += h / 6.0 * (k1_w + 2.0 * k2_w + 2.0 * k3_w + k4_w);
    start = end;
  }
  *a = w.topRows<kStateSize>().transpose();
  *b = w.bottomRows<kInputSize>().transpose();
  return state;
}

}  // namespace kart
