#pragma once
// The rear axle's friction ellipse as a soft constraint of the plan: braking and cornering
// share the rear tyres (the plant's, sim/tyre.h), which the prediction model (a GP above
// all) need not know.

#include "controller/cost_term.h"
#include "models/kart_params.h"

namespace kart {

class RearGripEstimate;

/// The rear axle's grip a state asks for beyond what the axle has, from the kart's
/// parameters. Per unit of the mass the rear axle carries statically (m l_f / L), the axle
/// transmits
///   a_x = share acc L / l_f   (share: the rear's part of the brakes when acc < 0, else 1:
///                              the motors drive the rear wheels),
///   a_y = vx r                (quasi-steady cornering: each axle carries its part of m a_y),
/// and its peak is D_r (1 + h acc / (g l_f)), D_r the rear Magic Formula's peak, with the
/// longitudinal load transfer. The excess is
///   sqrt(a_x^2 + a_y^2 + eps^2) - share use D_r (1 + h acc / (g l_f))   [m/s^2],
/// eps = 0.1 m/s^2 keeping it differentiable at rest, `share` the part of the kart's rear
/// grip the plant is believed to have (1, or an online estimate: RearGripEstimate). It
/// depends on vx, r and acc only.
class RearGrip {
 public:
  /// `use`: the share of the peak counted as available, > 0.
  RearGrip(const KartParams& params, double use);
  /// The excess at state x [m/s^2] (negative: grip to spare) on tyres with `share` (> 0) of
  /// the kart's rear grip, with d excess / dx into `gradient` if non-null.
  double excess(const StateVector& x, double share = 1.0, StateVector* gradient = nullptr) const;

 private:
  double brake_share_;  ///< share L / l_f when braking
  double drive_share_;  ///< L / l_f
  double available_;    ///< use D_r [m/s^2]
  double transfer_;     ///< h / (g l_f) [s^2/m]
};

/// 1/2 (sqrt(W h_j) max(0, excess(x_j)))^2 at j = 1..N-1, W the weight per metre of horizon.
class RearGripTerm final : public CostTerm {
 public:
  /// With `estimate` (which must outlive the term) the excess counts its share() of the
  /// rear grip at each evaluation, else all of it.
  RearGripTerm(const KartParams& params, double use, double weight,
               const RearGripEstimate* estimate);
  std::string_view name() const override { return "rear grip"; }
  CostNodes nodes() const override { return CostNodes::kInnerStages; }
  double evaluate(const CostContext& context, int j, const StateVector& x, const InputVector* u,
                  const NodeDerivatives& out) const override;

  /// The residual at node j, sqrt(W h_j) max(0, excess(x)), the cost being 1/2 r^2, with
  /// dr/dx into `jacobian` if non-null.
  double residual(const CostContext& context, int j, const StateVector& x,
                  StateVector* jacobian) const;
  const RearGrip& grip() const { return grip_; }
  /// The share of the rear grip counted now: the estimate's, or 1.
  double share() const;

 private:
  RearGrip grip_;
  double weight_;
  const RearGripEstimate* estimate_;
};

}  // namespace kart
