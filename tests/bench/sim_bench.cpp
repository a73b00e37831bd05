// Speed of the plant: simulated seconds per wall second ("real_time_factor") at 1 kHz
// physics. Baseline: Bullet stepping the bare chassis box on the ground plane, no wheels,
// which is the floor any Bullet plant pays.

#include <benchmark/benchmark.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>

#include "sim/kart_plant.h"
#include "sim/sim_vehicle.h"

namespace {

constexpr int kStepsPerIteration = 1000;  // one simulated second

/// A gentle slalom at speed: every part of the wheel model is busy.
kart::Command slalomCommand(double t) { return {0.3, 0.1 * std::sin(1.3 * t), 0.2}; }

void BM_BareBulletChassis(benchmark::State& state) {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher(&collision_config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &collision_config);
  world.setGravity(btVector3(0, 0, 0));
  btStaticPlaneShape ground_shape(btVector3(0, 0, 1), 0);
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0.0, nullptr, &ground_shape));
  world.addRigidBody(&ground);
  btBoxShape box(btVector3(0.85, 0.65, 0.18));
  btRigidBody::btRigidBodyConstructionInfo info(186.0, nullptr, &box, btVector3(12, 22, 20));
  info.m_startWorldTransform.setOrigin(btVector3(0, 0, 0.25));
  btRigidBody chassis(info);
  chassis.setActivationState(DISABLE_DEACTIVATION);
  chassis.setLinearVelocity(btVector3(5, 0, 0));
  world.addRigidBody(&chassis);
  for (auto _ : state) {
    for (int i = 0; i < kStepsPerIteration; ++i) world.stepSimulation(1e-3, 0);
  }
  benchmark::DoNotOptimize(chassis.getCenterOfMassPosition());
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  world.removeRigidBody(&chassis);
  world.removeRigidBody(&ground);
}
BENCHMARK(BM_BareBulletChassis)->Unit(benchmark::kMillisecond);

void BM_PlantAt1kHz(benchmark::State& state) {
  kart::sim::KartPlant plant(kart::KartParams{}, kart::sim::SimConfig{}, {{0, 0, 0}, 5.0});
  for (auto _ : state) {
    for (int i = 0; i < kStepsPerIteration; ++i) {
      if (i % 50 == 0) plant.setCommand(slalomCommand(plant.state().time));  // 20 Hz control
      plant.step();
    }
  }
  benchmark::DoNotOptimize(plant.state().x);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantAt1kHz)->Unit(benchmark::kMillisecond);

void BM_SimVehicleWithSensorsAndLog(benchmark::State& state) {
  kart::sim::SimConfig config;
  config.sensors.imu.noise_std = 0.1;
  kart::sim::SimVehicle vehicle(kart::KartParams{}, config, {{0, 0, 0}, 5.0});
  for (auto _ : state) {
    const double start = vehicle.time();
    for (int k = 1; k <= 20; ++k) {  // 20 Hz control for one second
      vehicle.send(slalomCommand(vehicle.time()));
      vehicle.waitUntil(start + 0.05 * k);
      benchmark::DoNotOptimize(vehicle.read());
    }
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimVehicleWithSensorsAndLog)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
