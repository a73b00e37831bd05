#pragma once
// Explicit Runge-Kutta 4 in arc length for the spatial dynamics, with the sensitivities of
// the end state to the start state and the (held) input: the shooting map of the OCP.

#include "models/spatial_dynamics.h"

namespace kart {

/// Integrates dx/ds from s0 over `length` [m] in `steps` equal RK4 steps with u held.
/// With non-null `a` and `b` also d x_end / d x and d x_end / d u.
StateVector integrateRk4(const SpatialDynamics& dynamics, double s0, double length, int steps,
                         const StateVector& x, const InputVector& u, StateJacobian* a = nullptr,
                         InputJacobian* b = nullptr);

}  // namespace kart
