#pragma once
// A GP model file's acceleration model: its GPs added to the file's prior. A black box
// (GpPrior::kZero, the paper's) has none: the GPs are the accelerations. A grey box
// (GpPrior::kNominal, past the paper, docs/gp.md) adds them to the nominal physics model, so
// that where the GPs have no data the model reverts to the physics instead of to no
// acceleration at all, which is where a black-box GP lets an optimiser find accelerations
// the kart does not have. Every user of a model file composes it here, both ways: the
// prediction (PriorPlusGpModel) and the GPs' training target (gpResidualTarget).

#include <string>

#include "models/acceleration_model.h"
#include "models/gp_model_file.h"

namespace kart {

/// The prior of a model file with prior `kind`: `nominal` for GpPrior::kNominal, none (null)
/// for GpPrior::kZero. The result refers to `nominal`.
inline const AccelerationModel* gpPriorModel(GpPrior kind, const AccelerationModel& nominal) {
  return kind == GpPrior::kNominal ? &nominal : nullptr;
}

/// The GPs' training target for the accelerations `measured` at `input`: what `prior` (null:
/// none) gets wrong of them.
inline AccelerationOutput gpResidualTarget(const AccelerationModel* prior,
                                           const AccelerationInput& input,
                                           const AccelerationOutput& measured) {
  return prior == nullptr ? measured : (measured - prior->evaluate(input)).eval();
}

/// prior(x) + gp(x), and the sum of their Jacobians; gp(x) alone without a prior. Holds
/// references: both models must outlive it.
class PriorPlusGpModel final : public AccelerationModel {
 public:
  /// `prior`: null for none (a black box).
  PriorPlusGpModel(const AccelerationModel* prior, const AccelerationModel& gp)
      : prior_(prior), gp_(gp) {}

  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian = nullptr) const override {
    if (prior_ == nullptr) return gp_.evaluate(input, jacobian);
    if (jacobian == nullptr) return prior_->evaluate(input) + gp_.evaluate(input);
    AccelerationJacobian gp_jacobian;
    AccelerationOutput sum = prior_->evaluate(input, jacobian) + gp_.evaluate(input, &gp_jacobian);
    *jacobian += gp_jacobian;
    return sum;
  }
  /// "gp-..." alone, "nominal+gp-..." with the prior.
  std::string name() const override {
    return prior_ == nullptr ? gp_.name() : prior_->name() + "+" + gp_.name();
  }
  /// The GPs' uncertainty: the prior is taken as exact.
  bool hasUncertainty() const override { return gp_.hasUncertainty(); }
  AccelerationOutput standardDeviation(const AccelerationInput& input,
                                       AccelerationJacobian* jacobian = nullptr) const override {
    return gp_.standardDeviation(input, jacobian);
  }
  AccelerationOutput standardDeviationAbove(const AccelerationInput& input,
                                            const AccelerationOutput& floor,
                                            AccelerationJacobian* jacobian) const override {
    return gp_.standardDeviationAbove(input, floor, jacobian);
  }
  /// The prior, or null.
  const AccelerationModel* prior() const { return prior_; }

 private:
  const AccelerationModel* prior_;
  const AccelerationModel& gp_;
};

}  // namespace kart
