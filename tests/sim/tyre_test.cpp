// The Magic Formula, its combined-slip weighting and the relaxation of slip.

#include "sim/tyre.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace kart::sim {
namespace {

TEST(MagicFormula, PeaksAtDWhereTheSineArgumentIsAQuarterTurn) {
  const MagicFormula mf{9.0, 1.3, 0.8, 0.0};
  // With E = 0 the peak is where C atan(B x) = pi/2.
  const double x_peak = std::tan(M_PI / (2.0 * mf.c)) / mf.b;
  EXPECT_NEAR(mf(x_peak), mf.d, 1e-12);
  EXPECT_LT(mf(0.9 * x_peak), mf.d);
  EXPECT_LT(mf(1.1 * x_peak), mf.d);
  EXPECT_NEAR(mf(-x_peak), -mf.d, 1e-12);
}

TEST(MagicFormula, SlopeAtZeroIsBCD) {
  const MagicFormula mf{9.0, 1.1, 0.75, 0.4};
  const double h = 1e-6;
  EXPECT_NEAR((mf(h) - mf(-h)) / (2.0 * h), mf.slopeAtZero(), 1e-6);
}

TEST(MagicFormula, CurvatureFactorMovesThePeakOut) {
  const MagicFormula flat{9.0, 1.3, 0.8, 0.0};
  const MagicFormula curved{9.0, 1.3, 0.8, 0.5};
  // E > 0 reduces the sine argument past the linear range: less force at the same slip.
  EXPECT_LT(curved(0.2), flat(0.2));
  EXPECT_NEAR(curved(0.001), flat(0.001), 1e-6);
}

TEST(TyreForce, PureSlipGivesTheMagicFormulaTimesTheLoad) {
  TyreModel tyre;
  tyre.lateral = {9.0, 1.0, 0.8, 0.0};
  tyre.longitudinal = {12.0, 1.65, 0.8, 0.0};
  const TyreForce lateral = tyreForce(tyre, 0.1, 0.0, 500.0);
  EXPECT_NEAR(lateral.lateral, 500.0 * tyre.lateral(0.1), 1e-9);
  EXPECT_EQ(lateral.longitudinal, 0.0);
  const TyreForce longitudinal = tyreForce(tyre, 0.0, -0.05, 500.0);
  EXPECT_NEAR(longitudinal.longitudinal, 500.0 * tyre.longitudinal(-0.05), 1e-9);
  EXPECT_EQ(longitudinal.lateral, 0.0);
  EXPECT_EQ(tyreForce(tyre, 0.1, 0.1, 0.0).lateral, 0.0);
}

TEST(TyreForce, CombinedSlipStaysInsideTheFrictionCircleAndWeakensBoth) {
  TyreModel tyre;
  tyre.lateral = {9.0, 1.0, 0.8, 0.0};
  tyre.longitudinal = {12.0, 1.65, 0.8, 0.0};
  const double load = 600.0;
  for (double alpha = -0.6; alpha <= 0.6; alpha += 0.05) {
    for (double kappa = -0.5; kappa <= 0.5; kappa += 0.05) {
      const TyreForce f = tyreForce(tyre, alpha, kappa, load);
      EXPECT_LE(std::hypot(f.longitudinal, f.lateral), 1.02 * 0.8 * load)
          << "alpha " << alpha << " kappa " << kappa;
      EXPECT_LE(std::abs(f.lateral), std::abs(load * tyre.lateral(alpha)) + 1e-9);
      EXPECT_LE(std::abs(f.longitudinal), std::abs(load * tyre.longitudinal(kappa)) + 1e-9);
    }
  }
  // Driving hard leaves less side force.
  EXPECT_LT(tyreForce(tyre, 0.1, 0.2, load).lateral, 0.8 * tyreForce(tyre, 0.1, 0.0, load).lateral);
}

TEST(FrictionEllipse, BoundsTheCombinedForceAndKeepsItsDirection) {
  TyreModel tyre;  // the plant's combined-slip coefficients
  tyre.lateral = {10.0, 1.3, 0.78, 0.0};
  tyre.longitudinal = {12.0, 1.65, 0.74, 0.0};
  const double load = 600.0;
  double raw_worst = 0.0;
  for (double alpha = -1.4; alpha <= 1.4; alpha += 0.05) {
    for (double kappa = -1.0; kappa <= 1.0; kappa += 0.05) {
      const TyreForce raw = tyreForce(tyre, alpha, kappa, load);
      raw_worst = std::max(raw_worst, frictionEllipseUse(tyre, raw, load));
      const TyreForce limited = limitToFrictionEllipse(tyre, raw, load);
      ASSERT_LE(frictionEllipseUse(tyre, limited, load), 1.0 + 1e-12);
      EXPECT_NEAR(std::atan2(limited.lateral, limited.longitudinal),
                  std::atan2(raw.lateral, raw.longitudinal), 1e-12);
      if (frictionEllipseUse(tyre, raw, load) <= 1.0) {
        EXPECT_EQ(limited.lateral, raw.lateral);
        EXPECT_EQ(limited.longitudinal, raw.longitudinal);
      }
    }
  }
  // MF 5.2's weighting alone leaves the ellipse (by under 1 % here) at large combined slip.
  EXPECT_GT(raw_worst, 1.0);
  // On the axes the ellipse is the pure-slip peak; without load no force passes.
  EXPECT_NEAR(frictionEllipseUse(tyre, {0.0, 0.78 * load}, load), 1.0, 1e-12);
  EXPECT_NEAR(frictionEllipseUse(tyre, {0.74 * load, 0.0}, load), 1.0, 1e-12);
  const TyreForce none = limitToFrictionEllipse(tyre, {10.0, 10.0}, 0.0);
  EXPECT_EQ(none.lateral, 0.0);
  EXPECT_EQ(none.longitudinal, 0.0);
}

TEST(RelaxSlip, ReachesTheKinematicSlipInSteadyState) {
  const Relaxation relaxation;
  TyreDeflection deflection;
  const double vx = 8.0, vy = -0.4, slip_forward = 0.16;
  for (int i = 0; i < 5000; ++i) relaxSlip(deflection, relaxation, vx, slip_forward, vy, 1e-3);
  EXPECT_NEAR(slipAngle(deflection, relaxation), -std::atan(vy / vx), 1e-9);
  EXPECT_NEAR(slipRatio(deflection, relaxation), slip_forward / vx, 1e-9);
}

TEST(RelaxSlip, LagsOverTheRelaxationLength) {
  const Relaxation relaxation;
  TyreDeflection deflection;
  const double vx = 5.0, vy = -0.5;
  // After rolling one relaxation length the slip has covered 1 - 1/e of its step.
  const double dt = 1e-4;
  const int steps = static_cast<int>(std::round(relaxation.lateral_m / vx / dt));
  for (int i = 0; i < steps; ++i) relaxSlip(deflection, relaxation, vx, 0.0, vy, dt);
  const double fraction = std::tan(slipAngle(deflection, relaxation)) / (-vy / vx);
  EXPECT_NEAR(fraction, 1.0 - std::exp(-1.0), 2e-3);
}

TEST(RelaxSlip, StaysBoundedAtStandstill) {
  const Relaxation relaxation;
  TyreDeflection deflection;
  for (int i = 0; i < 100000; ++i) relaxSlip(deflection, relaxation, 0.0, 3.0, 2.0, 1e-3);
  EXPECT_LE(std::abs(slipRatio(deflection, relaxation)), relaxation.max_slip_ratio);
  EXPECT_LE(std::abs(slipAngle(deflection, relaxation)), relaxation.max_slip_angle_rad + 1e-12);
}

}  // namespace
}  // namespace kart::sim
