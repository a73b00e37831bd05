#include "controller/costs/cost_terms.h"

#include "controller/costs/input_rates.h"
#include "controller/costs/rear_grip.h"
#include "controller/costs/state_weights.h"
#include "controller/costs/terminal.h"

namespace kart {

std::vector<std::shared_ptr<const CostTerm>> makeCostTerms(const CostTermInputs& in) {
  const OcpWeights& w = in.settings.weights;
  std::vector<std::shared_ptr<const CostTerm>> terms;
  terms.push_back(std::make_shared<InputRatesTerm>(w));
  terms.push_back(std::make_shared<StateWeightsTerm>(w));
  if (in.penalty.weight > 0.0 && in.models_have_uncertainty) {
    terms.push_back(std::make_shared<UncertaintyTerm>(in.penalty));
  }
  if (w.rear_grip > 0.0) {
    terms.push_back(std::make_shared<RearGripTerm>(in.params, in.settings.bounds.rear_grip_use,
                                                   w.rear_grip, in.rear_grip));
  }
  terms.push_back(std::make_shared<TerminalTerm>(w));
  return terms;
}

}  // namespace kart
