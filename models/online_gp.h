#pragma once
// A local GP that learns while it is used: samples offered one at a time join its point set
// (the dictionary) by Subset of Data's rule on the local GP, the posterior variance given the
// sample's T_NN nearest points (which bounds the variance given all points from above, and
// is the uncertainty the LbNMPC plans with); a sample that the points near it contradict (a
// plant that changed) makes the dictionary forget those points and discount (weigh less)
// those a little farther away; optionally, a bias too small for any one sample to contradict
// shows in the running mean of the standardised errors of the samples near a point it started
// with (the offline data), and such points whose mean drifts past a bound are forgotten or
// discounted in the same way and the sample joins; a full dictionary forgets the oldest of
// the sample's neighbours. Each offer costs O(n + T_NN^3) for n points (no factor of the
// whole set is kept: docs/gp.md). The hyperparameters stay the offline training's.

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "common/range.h"
#include "models/local_gp.h"
#include "models/rear_grip_estimate.h"

namespace kart {

/// How the LbNMPC's GPs learn online (the race config's and the kart node's `gp.online`).
struct OnlineGpSettings {
  bool enabled = false;
  /// Points per output at most (the dictionary's budget, its memory reserved up front); a
  /// full dictionary (or a model file with more) forgets the oldest of a new point's
  /// neighbours for it.
  int max_points = 1000;
  /// A sample is kept where the local GP's posterior variance exceeds this many sigma_n^2
  /// (SoD's threshold).
  double sod_threshold = 1.0;
  /// A sample whose target is more than this many predictive stds from the local GP's mean
  /// contradicts the points near it. The default is chosen on a plant that changes mid-race
  /// across data and sensor-noise seeds (docs/gp.md).
  double contradiction_sigmas = 2.0;
  /// The points a contradicting sample makes the dictionary forget: within this scaled
  /// distance of it (in lengthscales), with targets more than contradiction_sigmas sqrt(2)
  /// sigma_n from its own.
  double forget_radius = 0.5;
  int max_forgotten = 8;  ///< points one sample makes it forget at most
  /// Contradicted points beyond forget_radius but within this scaled distance [lengthscales]
  /// are discounted instead: their noise variance is multiplied by discount_factor (up to
  /// max_noise_scale sigma_n^2), so that they weigh less against new points near them but
  /// still hold the mean where no new point is (forgetting them would open holes).
  double discount_radius = 1.5;
  double discount_factor = 4.0;
  double max_noise_scale = 100.0;
  /// Each point the dictionary started with (the offline data, of another plant or time)
  /// keeps a running mean of the standardised errors (y - mean) / predictive std of the
  /// samples offered within discount_radius of it, each sample weighing drift_rate (an
  /// exponential moving average; 0: none kept, the default). A point whose mean passes
  /// drift_sigmas, the same sign as the sample's error, is biased by the plant, not by the
  /// noise: it is forgotten within forget_radius (up to max_forgotten) or discounted beyond,
  /// as a contradicted one, its mean reset, and the sample joins. Points learnt online hold
  /// the plant as driven and are not questioned so. It learns a small bias faster but costs
  /// clean races: off unless asked for (docs/gp.md).
  double drift_rate = 0.0;
  double drift_sigmas = 0.5;
  /// The causal target estimate: smoothed over this many control periods after the sample.
  int lag_steps = 4;
  double min_speed_m_per_s = 3.0;  ///< samples slower than this are not offered [m/s]
  /// While learning, the LbNMPC's speed cap (GpControllerSettings::speed_within_data) is at
  /// least this far above the fastest sample learnt: the kart explores that much faster than
  /// it has driven, and the cap rises as it learns [m/s].
  double speed_margin_m_per_s = 0.5;
  /// While learning, the OCP weighs the rear-grip penalty (OcpWeights::rear_grip) at least
  /// this much [1/(m (m/s^2)^2)]: a model that is learning a changed plant lags it, and the
  /// penalty, built from the kart's parameters and not from the model, keeps the plans off
  /// the rear tyres' limit meanwhile. 0: the OCP's own weight.
  double rear_grip_weight = 10.0;
  /// While learning, the rear-grip penalty counts the share of the rear tyres' peak that
  /// this estimate finds in the measurements (RearGripEstimate), not all of it.
  RearGripEstimateSettings grip;
  /// While learning, a grey box's prior (the nominal model) has that share of the rear
  /// tyres' peak too (NominalModel::setRearGripShare): where the GPs have no data (a slide,
  /// a corner exit under drive) the model reverts to the rear grip measured, not the
  /// parameters', and a sample's target is the residual on that prior. It learns a plant
  /// with less grip sooner but moves the model where the plant did not change: off unless
  /// asked for (docs/gp.md).
  bool grip_prior = false;
  /// Updates start only while the control step (its solve included) has used less than this
  /// [ms]; samples not reached wait for a later period (up to queue_length, the oldest
  /// dropped beyond). 0: no limit (every sample at once: deterministic, for simulations).
  double max_step_ms = 0.0;
  int queue_length = 8;

  template <class Visitor>
  void visit(Visitor& v) {
    v("enabled", enabled, "learn while driving");
    v("max_points", max_points, "points per output at most (memory reserved)", Range{1, 100000});
    v("sod_threshold", sod_threshold, "keep a sample whose variance exceeds this many sigma_n^2",
      Range{0, 1e6});
    v("contradiction_sigmas", contradiction_sigmas,
      "a sample this many predictive stds off the mean contradicts its neighbours",
      Range::above(0, 100));
    v("forget_radius", forget_radius, "contradicted points within this distance [lengthscales]",
      Range{0, 100});
    v("max_forgotten", max_forgotten, "points one sample makes the model forget at most",
      Range{0, 1000});
    v("discount_radius", discount_radius,
      "contradicted points up to this distance, beyond forget_radius, weigh less [lengthscales]",
      Range{0, 100});
    v("discount_factor", discount_factor, "a contradiction multiplies their noise variance by this",
      Range{1, 1e6});
    v("max_noise_scale", max_noise_scale, "a point's noise variance at most [sigma_n^2]",
      Range{1, 1e6});
    v("drift_rate", drift_rate,
      "weight of a sample in its neighbours' running mean of standardised errors; 0: none",
      Range{0, 1});
    v("drift_sigmas", drift_sigmas,
      "a point whose running mean passes this is forgotten or discounted; the sample joins",
      Range::above(0, 100));
    v("lag_steps", lag_steps, "lag of the causal target estimate [control periods]", Range{0, 100});
    v("min_speed_m_per_s", min_speed_m_per_s, "samples slower than this are not learnt [m/s]",
      Range{0, 50});
    v("speed_margin_m_per_s", speed_margin_m_per_s,
      "the speed cap at least this far above the fastest sample learnt (exploration) [m/s]",
      Range{0, 50});
    v("rear_grip_weight", rear_grip_weight,
      "while learning, the OCP's rear-grip weight at least this [1/(m (m/s^2)^2)]", Range{0, 1e8});
    v("grip", grip, "the online estimate of the rear tyres' grip the rear-grip penalty counts");
    v("grip_prior", grip_prior, "a grey box's prior counts the rear grip estimated too");
    v("max_step_ms", max_step_ms, "updates start only before the step has used this [ms]; 0: any",
      Range{0, 1e4});
    v("queue_length", queue_length, "samples waiting for update time at most", Range{1, 1000});
  }
};

/// Throws InputError naming `source` and the field for settings that cannot learn.
void validateOnlineGpSettings(const OnlineGpSettings& settings, const std::string& source);

/// The room a local GP on `points` points needs to learn with `settings`.
inline Eigen::Index onlineCapacity(Eigen::Index points, const OnlineGpSettings& settings) {
  return std::max<Eigen::Index>(points, settings.max_points);
}

/// What offering a sample did.
enum class OnlineUpdate : std::uint8_t {
  kRejected,  ///< the points already explain it
  kAdded,     ///< kept: the posterior variance there was above the threshold
  kReplaced,  ///< kept: it contradicted the points near it, which were forgotten
  kDrifted,   ///< kept: points near it had drifted running error means; they were retired
};

/// One output's dictionary. Not thread-safe; the GP's workspaces see the change at their
/// next selection.
class OnlineGp {
 public:
  /// Learns into `gp`, which must outlive this and have room for max(its points,
  /// settings.max_points) (onlineCapacity()): its capacity is the budget. Throws
  /// std::invalid_argument for less room or invalid settings.
  OnlineGp(NearestNeighbourGp& gp, const OnlineGpSettings& settings);

  /// Offers the sample (x, y): x the model's input, y the GP's target (the residual for a
  /// grey box). Allocates nothing.
  OnlineUpdate offer(const double* x, double y);

  long added() const { return added_; }            ///< samples kept
  long forgotten() const { return forgotten_; }    ///< points forgotten
  long discounted() const { return discounted_; }  ///< discounts of a point
 private:
  void add(const double* x, double y);
  void forget(Eigen::Index row);
  /// Marks `row`, at squared scaled distance `distance_squared` from the sample, to be
  /// forgotten if within forget_radius and fewer than max_forgotten are marked, else
  /// discounts it if within discount_radius; farther, leaves it be.
  void retire(Eigen::Index row, double distance_squared);
  /// Forgets the rows marked.
  void forgetRetired();
  /// Moves the running error means of the probe's offline points within discount_radius of
  /// the sample x towards its standardised error z, and retires those whose mean passed
  /// drift_sigmas with z's sign. Returns how many it retired.
  int updateDrift(const double* x, double z);
  /// Forgets the one of `rows` that came first (the smallest stamp).
  void forgetOldestOf(const std::vector<Eigen::Index>& rows);

  NearestNeighbourGp& gp_;
  OnlineGpSettings settings_;
  double noise_variance_;
  LocalGpWorkspace probe_;  ///< the local GP at the sample
  Eigen::VectorXd drift_;   ///< per row: the running mean of the standardised errors near it
  std::vector<Eigen::Index> doomed_;
  long added_ = 0, forgotten_ = 0, discounted_ = 0;
  std::uint64_t first_learnt_ = 0;  ///< stamps from here on are of points learnt online
};

}  // namespace kart
