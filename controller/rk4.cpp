#include "controller/rk4.h"

namespace kart {

StateVector integrateRk4(const SpatialDynamics& dynamics, double s0, double length, int steps,
                         const StateVector& x, const InputVector& u, StateJacobian* a,
                         InputJacobian* b) {
  const double h = length / steps;
  StateVector state = x;
  if (a == nullptr || b == nullptr) {
    for (int i = 0; i < steps; ++i) {
      const double s = s0 + i * h;
      const StateVector k1 = dynamics.derivative(s, state, u);
      const StateVector k2 = dynamics.derivative(s + 0.5 * h, state + 0.5 * h * k1, u);
      const StateVector k3 = dynamics.derivative(s + 0.5 * h, state + 0.5 * h * k2, u);
      const StateVector k4 = dynamics.derivative(s + h, state + h * k3, u);
      state += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    return state;
  }
  // Forward sensitivities: each stage's K = f_x X_stage + f_u, with X the stage state's
  // derivative with respect to (x, u).
  StateJacobian x_x = StateJacobian::Identity();
  InputJacobian x_u = InputJacobian::Zero();
  StateJacobian f_x;
  InputJacobian f_u;
  auto stage = [&](double s, const StateVector& z, const StateJacobian& z_x,
                   const InputJacobian& z_u, StateJacobian& k_x, InputJacobian& k_u) {
    StateVector k = dynamics.derivative(s, z, u, &f_x, &f_u);
    k_x.noalias() = f_x.lazyProduct(z_x);
    k_u.noalias() = f_x.lazyProduct(z_u);
    k_u += f_u;
    return k;
  };
  StateJacobian k1_x, k2_x, k3_x, k4_x;
  InputJacobian k1_u, k2_u, k3_u, k4_u;
  for (int i = 0; i < steps; ++i) {
    const double s = s0 + i * h;
    const StateVector k1 = stage(s, state, x_x, x_u, k1_x, k1_u);
    const StateVector k2 = stage(s + 0.5 * h, state + 0.5 * h * k1, x_x + 0.5 * h * k1_x,
                                 x_u + 0.5 * h * k1_u, k2_x, k2_u);
    const StateVector k3 = stage(s + 0.5 * h, state + 0.5 * h * k2, x_x + 0.5 * h * k2_x,
                                 x_u + 0.5 * h * k2_u, k3_x, k3_u);
    const StateVector k4 = stage(s + h, state + h * k3, x_x + h * k3_x, x_u + h * k3_u, k4_x, k4_u);
    state += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    x_x += h / 6.0 * (k1_x + 2.0 * k2_x + 2.0 * k3_x + k4_x);
    x_u += h / 6.0 * (k1_u + 2.0 * k2_u + 2.0 * k3_u + k4_u);
  }
  *a = x_x;
  *b = x_u;
  return state;
}

}  // namespace kart
