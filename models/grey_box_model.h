#pragma once
// The grey-box acceleration model: a prior (the nominal physics model) plus a learned
// residual (a GP trained on what the prior gets wrong). Where the residual has no data its
// GP reverts to zero, so the model reverts to the physics instead of to no acceleration at
// all, which is where a black-box GP lets an optimiser find accelerations the kart does
// not have (past the paper, docs/gp.md).

#include <string>

#include "models/acceleration_model.h"

namespace kart {

/// prior(x) + residual(x), and the sum of their Jacobians. Holds references: both models
/// must outlive it.
class GreyBoxModel final : public AccelerationModel {
 public:
  GreyBoxModel(const AccelerationModel& prior, const AccelerationModel& residual)
      : prior_(prior), residual_(residual) {}

  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian = nullptr) const override {
    if (jacobian == nullptr) return prior_.evaluate(input) + residual_.evaluate(input);
    AccelerationJacobian residual_jacobian;
    AccelerationOutput sum =
        prior_.evaluate(input, jacobian) + residual_.evaluate(input, &residual_jacobian);
    *jacobian += residual_jacobian;
    return sum;
  }
  std::string name() const override { return prior_.name() + "+" + residual_.name(); }
  /// The residual's uncertainty: the prior is taken as exact.
  bool hasUncertainty() const override { return residual_.hasUncertainty(); }
  AccelerationOutput standardDeviation(const AccelerationInput& input,
                                       AccelerationJacobian* jacobian = nullptr) const override {
    return residual_.standardDeviation(input, jacobian);
  }
  AccelerationOutput standardDeviationAbove(const AccelerationInput& input,
                                            const AccelerationOutput& floor,
                                            AccelerationJacobian* jacobian) const override {
    return residual_.standardDeviationAbove(input, floor, jacobian);
  }

 private:
  const AccelerationModel& prior_;
  const AccelerationModel& residual_;
};

}  // namespace kart
