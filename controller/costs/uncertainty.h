#pragma once
// The cautious LbNMPC's penalty on the model's uncertainty along the plan: it keeps the
// plan where the GP has data, as Hewing, Liniger and Zeilinger's cautious NMPC ("Cautious
// NMPC with Gaussian process dynamics for autonomous miniature race cars", ECC 2018) keeps
// it where the GP is certain.

#include "controller/cost_term.h"
#include "models/acceleration_model.h"

namespace kart {

/// At every node j = 1..N-1, for each output i of interval j's model, the cost adds
///   1/2 weight h_j (max(0, sigma_i(x_j) - limit_i) / scale_i)^2,
/// sigma_i the posterior standard deviation of the latent function at the node's model
/// input and h_j the interval's length [m]: a soft bound on the std, per metre of horizon.
/// Gauss-Newton keeps the square of the hinge's Jacobian as its curvature. A model without
/// uncertainty (the physics model) makes it zero.
struct UncertaintyPenalty {
  double weight = 0.0;  ///< [1/m]; 0: off (the paper's LbNMPC)
  /// The std each output may have free of cost, in the output's unit.
  AccelerationOutput limit = AccelerationOutput::Zero();
  /// The std's unit of cost per output (e.g. its GP's sigma_n), > 0.
  AccelerationOutput scale = AccelerationOutput::Ones();
};

/// Throws std::invalid_argument unless the weight is >= 0, the scales > 0 and the limits
/// finite.
void validateUncertaintyPenalty(const UncertaintyPenalty& penalty);

/// The penalty as a cost term at j = 1..N-1 (on the models of the OCP's intervals).
class UncertaintyTerm final : public CostTerm {
 public:
  /// The residual's Jacobian with respect to the node's state.
  using Jacobian = Eigen::Matrix<double, 2, kStateSize>;

  /// Throws std::invalid_argument for a negative weight, a scale <= 0 or a limit not finite.
  explicit UncertaintyTerm(const UncertaintyPenalty& penalty);
  std::string_view name() const override { return "uncertainty"; }
  CostNodes nodes() const override { return CostNodes::kInnerStages; }
  double evaluate(const CostContext& context, int j, const StateVector& x, const InputVector* u,
                  const NodeDerivatives& out) const override;

  /// The residual r at node j (the cost being 1/2 |r|^2), with dr/dx into `jacobian` if
  /// non-null.
  Eigen::Vector2d residual(const CostContext& context, int j, const StateVector& x,
                           Jacobian* jacobian) const;
  const UncertaintyPenalty& penalty() const { return penalty_; }

 private:
  UncertaintyPenalty penalty_;
};

}  // namespace kart
