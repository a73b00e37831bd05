#pragma once
// The OCP's standard cost terms, made from its settings: the one place a term is
// registered. A new term is a new file in this folder (a CostTerm, controller/cost_term.h)
// and one line in makeCostTerms (cost_terms.cpp).

#include <memory>
#include <vector>

#include "controller/cost_term.h"
#include "controller/costs/uncertainty.h"
#include "controller/ocp_settings.h"
#include "models/kart_params.h"

namespace kart {

class RearGripEstimate;

/// What the standard terms are made from.
struct CostTermInputs {
  const OcpSettings& settings;
  const KartParams& params;
  /// Whether the models the OCP shoots with have an uncertainty (the GP's).
  bool models_have_uncertainty = false;
  UncertaintyPenalty penalty;
  /// The rear-grip estimate the rear-grip term counts (null: all of the kart's grip).
  const RearGripEstimate* rear_grip = nullptr;
};

/// The cost terms the settings ask for, in the order the OCP sums them: the input rates,
/// the state weights, the uncertainty penalty (with a weight and models that have an
/// uncertainty), the rear-grip penalty (with a weight), the terminal cost.
std::vector<std::shared_ptr<const CostTerm>> makeCostTerms(const CostTermInputs& inputs);

}  // namespace kart
