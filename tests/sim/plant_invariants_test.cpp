// Invariants of the plant, checked at every physics step of manoeuvres up to and through a
// spin: no tyre transmits more than its friction ellipse allows at its load, the kart's
// acceleration stays within what the tyres' peaks can give, and its mechanical energy never
// grows by more than the motors put in.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/kart_plant.h"
#include "sim/open_loop.h"
#include "sim/tyre.h"

namespace kart::sim {
namespace {

constexpr double kG = 9.81;

struct Manoeuvre {
  std::string name;
  double start_speed_m_per_s;
  CommandSchedule schedule;
};

CommandSchedule fromFile(const std::string& name) {
  return loadSchedule(std::string(KART_SOURCE_DIR) + "/experiments/manoeuvres/" + name);
}

/// `acc` [m/s^2] and the column angle `steer` [rad] from t = 0 for `seconds`.
CommandSchedule held(double acc, double steer, double seconds) {
  return {{{0.0, {acc, steer, 0.0}}, {seconds, {acc, steer, 0.0}}}};
}

std::vector<Manoeuvre> manoeuvres() {
  return {
      // The open-loop ramp steer that ends in a spin, sliding sideways at up to 12 m/s.
      {"ramp steer at 9 m/s into a spin", 9.0, fromFile("ramp_steer.csv")},
      {"step steer at 9 m/s", 9.0, fromFile("step_steer.csv")},
      {"straight acceleration from rest", 0.0, fromFile("straight_acceleration.csv")},
      // Combined slip: full braking and full throttle with the wheel at full lock.
      {"braking at full lock from 12 m/s", 12.0, held(-10.0, 0.4, 6.0)},
      {"full throttle at full lock from 3 m/s", 3.0, held(6.0, 0.4, 8.0)},
  };
}

/// The largest peak friction coefficient of the plant's tyres, lateral or longitudinal.
double largestPeak(const KartPlant& plant) {
  double peak = 0.0;
  for (int i = 0; i < kWheelCount; ++i) {
    peak = std::max({peak, plant.tyre(i).lateral.d, plant.tyre(i).longitudinal.d});
  }
  return peak;
}

/// The command of `schedule` in force at `t` (its last row at or before t).
Command commandAt(const CommandSchedule& schedule, double t) {
  Command command = schedule.rows.front().command;
  for (const TimedCommand& row : schedule.rows) {
    if (row.time > t) break;
    command = row.command;
  }
  return command;
}

TEST(PlantInvariants, TyresStayInsideTheirFrictionEllipseAndTheKartWithinTheirGrip) {
  for (const Manoeuvre& m : manoeuvres()) {
    SCOPED_TRACE(m.name);
    KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, m.start_speed_m_per_s});
    const double grip = largestPeak(plant) * kG;
    double worst_use = 0.0, worst_lateral = 0.0, fastest_slide = 0.0;
    while (plant.state().time < m.schedule.duration()) {
      plant.setCommand(commandAt(m.schedule, plant.state().time));
      plant.step();
      const PlantState& s = plant.state();
      double load = 0.0;
      for (int i = 0; i < kWheelCount; ++i) {
        const WheelState& w = s.wheels[static_cast<std::size_t>(i)];
        load += w.normal_load_n;
        if (!w.in_contact) continue;
        const double use = frictionEllipseUse(
            plant.tyre(i), {w.force_longitudinal_n, w.force_lateral_n}, w.normal_load_n);
        worst_use = std::max(worst_use, use);
        ASSERT_LE(use, 1.0 + 1e-9) << "wheel " << i << " at t = " << s.time;
      }
      // The planar acceleration the tyres can give is at most peak * load / mass; the
      // load is the weight up to the vertical motion, which stays within 20 % here.
      const double limit = largestPeak(plant) * load / plant.params().chassis.mass_kg;
      ASSERT_LE(std::hypot(s.ax, s.ay), limit + 0.05) << "at t = " << s.time;
      worst_lateral = std::max(worst_lateral, std::abs(s.imu_ay));
      fastest_slide = std::max(fastest_slide, std::abs(s.vy));
    }
    EXPECT_LE(worst_lateral, 1.2 * grip);
    RecordProperty(m.name + " worst ellipse use", std::to_string(worst_use));
    if (m.name.find("spin") != std::string::npos) {
      EXPECT_GT(fastest_slide, 5.0) << "the ramp steer no longer ends in a slide";
      EXPECT_LE(worst_lateral, grip) << "the spin's lateral acceleration beyond the tyres' peak";
    }
  }
}

TEST(PlantInvariants, EnergyNeverGrowsByMoreThanTheMotorsPutIn) {
  // The energies at a step's two ends count the springs at the compressions of the wheel
  // update before it, a lag worth a few mJ at the largest compressions here; the patch
  // springs' energy, left out, would show as 0.2-0.5 J per step as a spin comes to rest.
  constexpr double kToleranceJ = 0.02;
  for (const Manoeuvre& m : manoeuvres()) {
    SCOPED_TRACE(m.name);
    KartPlant plant(KartParams{}, SimConfig{}, {{0.0, 0.0, 0.0}, m.start_speed_m_per_s});
    const double dt = plant.stepSeconds();
    const double start = plant.mechanicalEnergy();
    double energy = start, drive_work = 0.0;
    while (plant.state().time < m.schedule.duration()) {
      plant.setCommand(commandAt(m.schedule, plant.state().time));
      plant.step();
      const double next = plant.mechanicalEnergy();
      const double drive = std::max(0.0, plant.drivePower()) * dt;
      drive_work += drive;
      ASSERT_LE(next - energy, drive + kToleranceJ) << "at t = " << plant.state().time;
      energy = next;
    }
    EXPECT_LT(energy, start + drive_work);
    if (m.name.find("braking") != std::string::npos) {
      EXPECT_LT(energy, 0.05 * start) << "braking without drive should take the energy";
    }
  }
}

}  // namespace
}  // namespace kart::sim
