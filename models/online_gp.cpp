#include "models/online_gp.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateOnlineGpSettings(const OnlineGpSettings& s, const std::string& source) {
  checkRanges(s, source);
}

OnlineGp::OnlineGp(NearestNeighbourGp& gp, const OnlineGpSettings& settings)
    : gp_(gp),
      settings_((validateOnlineGpSettings(settings, "online GP settings"), settings)),
      noise_variance_(gp.hyperparameters().noise_std * gp.hyperparameters().noise_std) {
  if (gp.capacity() < onlineCapacity(gp.size(), settings)) {
    throw std::invalid_argument("online GP: the local GP has less room than max_points");
  }
  doomed_.reserve(static_cast<std::size_t>(settings.max_forgotten));
  for (Eigen::Index row = 0; row < gp.size(); ++row) {
    first_learnt_ = std::max(first_learnt_, gp.stamp(row) + 1);
  }
  drift_.setZero(gp.capacity());
  gp.reserve(probe_);
}

void OnlineGp::add(const double* x, double y) {
  // Full: the oldest of the sample's neighbours goes (the probe's rows are still valid: a
  // forgetting that changed them left room), so that the dictionary's budget does not
  // open holes far from where the kart drives.
  if (gp_.size() == gp_.capacity()) forgetOldestOf(probe_.rows);
  drift_(gp_.insert(x, y)) = 0.0;
  ++added_;
}

void OnlineGp::forget(Eigen::Index row) {
  const Eigen::Index last = gp_.size() - 1;
  gp_.remove(row);
  drift_(row) = drift_(last);  // the last row moved into it
  ++forgotten_;
}

void OnlineGp::retire(Eigen::Index row, double distance_squared) {
  const double forget = settings_.forget_radius, discount = settings_.discount_radius;
  if (distance_squared <= forget * forget &&
      static_cast<int>(doomed_.size()) < settings_.max_forgotten) {
    doomed_.push_back(row);
  } else if (distance_squared <= discount * discount) {
    gp_.discount(row, settings_.discount_factor, settings_.max_noise_scale);
    ++discounted_;
  }
}

void OnlineGp::forgetRetired() {
  // From the highest row down: a row's removal moves only the last row, then none of those
  // left.
  std::sort(doomed_.begin(), doomed_.end(), std::greater<>());
  for (const Eigen::Index row : doomed_) forget(row);
  doomed_.clear();
}

int OnlineGp::updateDrift(const double* x, double z) {
  if (settings_.drift_rate <= 0.0) return 0;
  const double radius_squared = settings_.discount_radius * settings_.discount_radius;
  int drifted = 0;
  for (const Eigen::Index row : probe_.rows) {      // not sorted by distance after an update
    if (gp_.stamp(row) >= first_learnt_) continue;  // learnt online: not questioned
    const double distance_squared = gp_.squaredDistance(x, row);
    if (distance_squared > radius_squared) continue;
    double& drift = drift_(row);
    drift += settings_.drift_rate * (z - drift);
    if (std::abs(drift) <= settings_.drift_sigmas || drift * z <= 0.0) continue;
    drift = 0.0;
    ++drifted;
    retire(row, distance_squared);
  }
  forgetRetired();
  return drifted;
}

void OnlineGp::forgetOldestOf(const std::vector<Eigen::Index>& rows) {
  Eigen::Index oldest = rows.front();
  for (const Eigen::Index row : rows) {
    if (gp_.stamp(row) < gp_.stamp(oldest)) oldest = row;
  }
  forget(oldest);
}

OnlineUpdate OnlineGp::offer(const double* x, double y) {
  const Eigen::Index d = gp_.inputSize();
  for (Eigen::Index i = 0; i < d; ++i) {
    if (!std::isfinite(x[i])) return OnlineUpdate::kRejected;
  }
  if (!std::isfinite(y)) return OnlineUpdate::kRejected;
  gp_.select(Eigen::Map<const Eigen::VectorXd>(x, d), probe_);
  const double mean = probe_.mean(x);
  const double variance = probe_.variance(x);
  const double kappa = settings_.contradiction_sigmas;
  const double error = (y - mean) / std::sqrt(variance + noise_variance_);
  if (std::abs(error) <= kappa) {
    if (updateDrift(x, error) > 0) {
      add(x, y);
      return OnlineUpdate::kDrifted;
    }
    if (variance <= settings_.sod_threshold * noise_variance_) return OnlineUpdate::kRejected;
    add(x, y);
    return OnlineUpdate::kAdded;
  }
  // It contradicts the points near it: those whose targets disagree with its own go or, a
  // little farther, weigh less.
  const double disagreement = kappa * std::sqrt(2.0 * noise_variance_);
  for (const Eigen::Index row : probe_.rows) {
    if (std::abs(gp_.target(row) - y) > disagreement) retire(row, gp_.squaredDistance(x, row));
  }
  forgetRetired();
  add(x, y);
  return OnlineUpdate::kReplaced;
}

}  // namespace kart
