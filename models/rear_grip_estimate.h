#pragma once
// How much of the nominal rear tyres' lateral force the plant has, estimated while the kart
// drives. Each sample of the causal target pipeline (the model input x and the estimated
// dvy/dt, dr/dt) gives the rear axle's lateral force per unit of mass from the planar
// balance of the single-track model (models/nominal_model.h):
//   m a_y = F_yf cos(delta) + F_yr,  Iz dr/dt = l_f F_yf cos(delta) - l_r F_yr + w_r m tv / 2,
//   so F_yr / m = (l_f a_y - (Iz / m) dr/dt + w_r tv / 2) / L,  a_y = dvy/dt + vx r,
// which needs neither the steering map nor the front tyre. The estimate is the least-squares
// ratio of these forces to the nominal model's rear force at the same x, with exponential
// forgetting, over the samples whose nominal rear force is large enough to tell a weaker
// tyre from noise; the share is that ratio less a tolerance for the nominal model's own
// error. Tyres that lost grip (wear, a wet surface, another plant) make it fall; the
// rear-grip penalty (controller/ocp.h, RearGrip) counts that share of the peak.

#include <string>

#include "models/causal_targets.h"
#include "models/nominal_model.h"

namespace kart {

/// The rear-grip estimate's settings (the race config's and the kart node's
/// `gp.online.grip`).
struct RearGripEstimateSettings {
  /// The estimate's memory in informative samples (the forgetting factor is 1 - 1/memory);
  /// 0: no estimate (the share stays 1).
  int memory = 50;
  /// Samples whose nominal rear force is below this [m/s^2, per unit of mass] are not
  /// counted: where the tyres are barely loaded sideways, a weaker tyre cannot be told
  /// from noise.
  double min_force_mps2 = 1.5;
  /// The share is kept in [min_share, 1]: never more grip than the kart's parameters, and
  /// not less than this however far the measurements go.
  double min_share = 0.5;
  /// The share is the ratio over (1 - tolerance), at most 1: a ratio above 1 - tolerance
  /// counts as the nominal model's own error on the kart it describes, not as lost grip
  /// (docs/controller.md gives the ratios measured).
  double tolerance = 0.05;

  template <class Visitor>
  void visit(Visitor& v) {
    v("memory", memory, "informative samples the rear-grip estimate remembers; 0: no estimate",
      Range{0, 1000000});
    v("min_force_mps2", min_force_mps2,
      "samples with a nominal rear force below this are not counted [m/s^2]", Range{0, 100});
    v("min_share", min_share, "the estimated share of the nominal rear grip at least this",
      Range::above(0, 1));
    v("tolerance", tolerance, "ratios above 1 - tolerance count as all of the grip", Range{0, 0.5});
  }
};

/// The estimate. Allocates nothing; not thread-safe.
class RearGripEstimate {
 public:
  /// Compares the measurements with the nominal model on `params` (the kart's parameters
  /// the rear-grip penalty uses). Throws InputError naming `source` for invalid settings.
  RearGripEstimate(const KartParams& params, const RearGripEstimateSettings& settings,
                   const std::string& source = "rear-grip estimate settings");

  /// Counts `sample` if its nominal rear force is at least min_force_mps2 (and its targets
  /// finite).
  void offer(const GpSample& sample);
  /// The share of the nominal rear lateral force the plant has, in [min_share, 1]; 1 before
  /// any sample (and with memory 0).
  double share() const { return share_; }
  /// The least-squares ratio of measured to nominal rear forces itself (1 before any sample).
  double ratio() const { return ratio_; }
  long samplesCounted() const { return counted_; }
  /// The rear axle's lateral force per unit of mass the sample's targets imply [m/s^2].
  double measuredRearForce(const GpSample& sample) const;

 private:
  NominalModel nominal_;
  RearGripEstimateSettings settings_;
  double forgetting_ = 1.0;
  /// Forgotten sums of measured x nominal and nominal^2 forces, begun at share 1 with the
  /// weight of `memory` samples at max(min_force, 1 m/s^2): a prior as weak as the data
  /// that replaces it.
  double cross_ = 0.0, nominal_squared_ = 0.0;
  double ratio_ = 1.0, share_ = 1.0;
  long counted_ = 0;
};

}  // namespace kart
