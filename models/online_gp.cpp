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
  distances_.setZero(gp.capacity());
  gp.reserve(probe_);
}

void OnlineGp::add(const double* x, double y) {
  // Full: the oldest of the sample's neighbours goes (the probe's rows are still valid: a
  // forgetting that changed them left room), so that the dictionary's budget does not
  // open holes far from where the kart drives.
  if (gp_.size() == gp_.capacity()) forgetOldestOf(probe_.rows);
  gp_.insert(x, y);
  ++added_;
}

void OnlineGp::forget(Eigen::Index row) {
  gp_.remove(row);
  ++forgotten_;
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
  if (std::abs(y - mean) <= kappa * std::sqrt(variance + noise_variance_)) {
    if (variance <= settings_.sod_threshold * noise_variance_) return OnlineUpdate::kRejected;
    add(x, y);
    return OnlineUpdate::kAdded;
  }
  // It contradicts the points near it: those whose targets disagree with its own go (from
  // the highest row down: a row's removal moves only the last row, then none of those left),
  // or, a little farther, weigh less.
  const double forget_squared = settings_.forget_radius * settings_.forget_radius;
  const double discount_squared = settings_.discount_radius * settings_.discount_radius;
  const double disagreement = kappa * std::sqrt(2.0 * noise_variance_);
  gp_.squaredDistances(x, distances_.data());
  doomed_.clear();
  for (const Eigen::Index row : probe_.rows) {  // nearest first
    const double distance_squared = distances_(row);
    if (distance_squared > std::max(forget_squared, discount_squared)) break;
    if (std::abs(gp_.target(row) - y) <= disagreement) continue;
    if (distance_squared <= forget_squared &&
        static_cast<int>(doomed_.size()) < settings_.max_forgotten) {
      doomed_.push_back(row);
    } else if (distance_squared <= discount_squared) {
      gp_.discount(row, settings_.discount_factor, settings_.max_noise_scale);
      ++discounted_;
    }
  }
  std::sort(doomed_.begin(), doomed_.end(), std::greater<>());
  for (const Eigen::Index row : doomed_) forget(row);
  add(x, y);
  return OnlineUpdate::kReplaced;
}

}  // namespace kart
