#pragma once
// Shared by the learning tests: a drive whose observations come from a plant the caller
// chooses, for an online learner to learn from.

#include <cmath>
#include <string>

#include "controller/vehicle_interface.h"
#include "models/acceleration_model.h"
#include "models/gp_model_file.h"

namespace kart::test {

/// A drive at 8-10 m/s through alternating turns on a plant whose yaw acceleration is the
/// shipped model's plus `extra`, or that is `physics` if set.
struct Drive {
  GpModelFile model = loadGpModel(std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json");
  NearestNeighbourGpModel base{model};  ///< what the model file says
  double extra = 1.5;                   ///< [rad/s^2]
  const AccelerationModel* physics = nullptr;
  double vx = 9.0, vy = 0.0, r = 0.0;
  AccelerationInput input;

  Command command(int k) const { return {0.2, 0.1 * std::sin(0.5 * 0.05 * k), 0.0}; }
  AccelerationOutput plant(const AccelerationInput& x) const {
    return physics != nullptr ? physics->evaluate(x)
                              : base.evaluate(x) + AccelerationOutput(0.0, extra);
  }
  /// The observation at step k, then the plant's motion to step k + 1 under command(k).
  Observation step(int k) {
    const double dt = 0.05;
    const Command c = command(k);
    input << vx, vy, r, c.acc, c.steer, c.tv;
    const AccelerationOutput a = plant(input);
    Observation o;
    o.time = k * dt;
    o.vx = vx, o.vy = vy, o.yaw_rate = r;
    o.ay = a(0) + r * vx;  // the IMU: dvy/dt + r vx
    vy += dt * a(0);
    r += dt * a(1);
    vx = 9.0 + std::sin(0.2 * k * dt);
    return o;
  }
};

}  // namespace kart::test
