#pragma once
// The one physical constant the simulator, the nominal model and the OCP share.

namespace kart {

/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.81;

}  // namespace kart
