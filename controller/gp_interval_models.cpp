#include "controller/gp_interval_models.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {

void validateGpControllerSettings(const GpControllerSettings& s, const std::string& source) {
  checkRanges(s, source);
  if (s.online.enabled && s.mode != GpMode::kNearestNeighbour) {
    throw InputError(source, 0, "online.enabled", "online learning needs mode nn");
  }
}

double fastestDataSpeed(const GpModelFile& model) {
  double fastest = 0.0;
  for (const GpOutputModel* output : {&model.dvy, &model.dyaw_rate}) {
    if (output->sod_inputs.rows() > 0) {
      fastest = std::max(fastest, output->sod_inputs.col(0).maxCoeff());
    }
  }
  return fastest;
}

AccelerationOutput gpCoverageBound(const GpModelFile& model) {
  AccelerationOutput bound;
  const GpOutputModel* outputs[2] = {&model.dvy, &model.dyaw_rate};
  for (int i = 0; i < 2; ++i) {
    bound(i) = outputs[i]->data_std + kCoverageNoiseMultiple * outputs[i]->hyper.noise_std;
  }
  return bound;
}

UncertaintyPenalty gpUncertaintyPenalty(const GpModelFile& model,
                                        const GpControllerSettings& settings) {
  UncertaintyPenalty penalty;
  penalty.weight = settings.cautious.weight;
  const GpOutputModel* outputs[2] = {&model.dvy, &model.dyaw_rate};
  for (int i = 0; i < 2; ++i) {
    const double noise = outputs[i]->hyper.noise_std;
    penalty.limit(i) = outputs[i]->data_std + settings.cautious.noise_multiple * noise;
    penalty.scale(i) = noise;
  }
  return penalty;
}

/// The local GPs of one node: fixed neighbour sets between two selections.
class GpNodeModel final : public AccelerationModel {
 public:
  AccelerationOutput evaluate(const AccelerationInput& input,
                              AccelerationJacobian* jacobian) const override {
    if (!dvy.ready() || !dyaw_rate.ready()) {
      throw std::logic_error("GP interval model evaluated before its neighbours were selected");
    }
    Eigen::Matrix<double, 6, 1> g0, g1;
    const double a = dvy.mean(input.data(), jacobian ? g0.data() : nullptr);
    const double b = dyaw_rate.mean(input.data(), jacobian ? g1.data() : nullptr);
    return stackGpOutputs(a, b, g0, g1, jacobian);
  }
  std::string name() const override { return "gp-nn-node"; }
  bool hasUncertainty() const override { return true; }
  AccelerationOutput standardDeviation(const AccelerationInput& input,
                                       AccelerationJacobian* jacobian) const override {
    return standardDeviationAbove(input, AccelerationOutput::Zero(), jacobian);
  }
  AccelerationOutput standardDeviationAbove(const AccelerationInput& input,
                                            const AccelerationOutput& floor,
                                            AccelerationJacobian* jacobian) const override {
    if (!dvy.ready() || !dyaw_rate.ready()) {
      throw std::logic_error("GP interval model evaluated before its neighbours were selected");
    }
    Eigen::Matrix<double, 6, 1> g0, g1;
    const double a =
        dvy.variance(input.data(), jacobian ? g0.data() : nullptr, floor(0) * std::abs(floor(0)));
    const double b = dyaw_rate.variance(input.data(), jacobian ? g1.data() : nullptr,
                                        floor(1) * std::abs(floor(1)));
    return stackGpStandardDeviations(a, b, g0, g1, jacobian);
  }

  LocalGpWorkspace dvy, dyaw_rate;
};

namespace {

int neighboursOf(const GpOutputModel& output, int setting) {
  return setting > 0 ? setting : output.t_nn;
}

/// The local GP of `output`, with room to learn if `online` is enabled.
NearestNeighbourGp localGpOf(const GpOutputModel& output, int t_nn_setting,
                             const OnlineGpSettings& online) {
  const Eigen::Index capacity =
      online.enabled ? onlineCapacity(output.sod_inputs.rows(), online) : 0;
  // A set that changes is searched exhaustively (the k-d tree is built once).
  return {output.sod_inputs,
          output.sod_targets,
          output.hyper,
          output.output_mean,
          neighboursOf(output, t_nn_setting),
          online.enabled ? NeighbourSearch::kExhaustive : NeighbourSearch::kAuto,
          capacity};
}

}  // namespace

GpIntervalModels::GpIntervalModels(const GpModelFile& model, const GpControllerSettings& settings,
                                   const AccelerationModel* prior)
    : settings_((validateGpControllerSettings(settings, "GP controller settings"), settings)),
      prior_(prior != nullptr ? gpPriorModel(model.prior, *prior) : nullptr),
      sod_(model),
      sod_model_(prior_, sod_),
      dvy_(localGpOf(model.dvy, settings.t_nn_dvy, settings.online)),
      dyaw_rate_(localGpOf(model.dyaw_rate, settings.t_nn_dyaw_rate, settings.online)),
      fastest_data_(fastestDataSpeed(model)) {
  if (model.prior == GpPrior::kNominal && prior == nullptr) {
    throw std::invalid_argument("GP interval models: a grey-box model file needs its prior");
  }
  if (settings.online.enabled) {
    dvy_online_ = std::make_unique<OnlineGp>(dvy_, settings.online);
    dyaw_rate_online_ = std::make_unique<OnlineGp>(dyaw_rate_, settings.online);
  }
  probe_ = std::make_unique<GpNodeModel>();
  dvy_.reserve(probe_->dvy);
  dyaw_rate_.reserve(probe_->dyaw_rate);
  probe_model_ = std::make_unique<PriorPlusGpModel>(prior_, *probe_);
}

GpIntervalModels::~GpIntervalModels() = default;

std::unique_ptr<GpIntervalModelsData> GpIntervalModels::createNodes(int intervals) const {
  if (intervals < 1) throw std::invalid_argument("GP interval models: need at least one interval");
  auto data = std::make_unique<GpIntervalModelsData>();
  const auto n = static_cast<std::size_t>(intervals);
  data->nodes_.reserve(n);
  data->models_.reserve(n);
  data->sites_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    data->nodes_.push_back(std::make_unique<GpNodeModel>());
    dvy_.reserve(data->nodes_.back()->dvy);  // no allocation in the loop, not even the first
    dyaw_rate_.reserve(data->nodes_.back()->dyaw_rate);
    data->models_.push_back(std::make_unique<PriorPlusGpModel>(prior_, *data->nodes_.back()));
  }
  return data;
}

const AccelerationModel& GpIntervalModels::intervalModel(const IntervalModelsData& data,
                                                         int j) const {
  if (settings_.mode == GpMode::kSubsetOfData) return sod_model_;
  return *static_cast<const GpIntervalModelsData&>(data).models_.at(static_cast<std::size_t>(j));
}

void GpIntervalModels::prepare(const OcpTrajectory& guess, IntervalModelsData& data) const {
  auto& nodes = static_cast<GpIntervalModelsData&>(data);
  const std::size_t n = nodes.nodes_.size();
  if (guess.x.size() < n) {
    throw std::invalid_argument("GP interval models: the guess has fewer nodes than intervals");
  }
  for (std::size_t j = 0; j < n; ++j) nodes.sites_[j] = accelerationInputOf(guess.x[j]);
  if (settings_.mode == GpMode::kSubsetOfData) return;
  for (std::size_t j = 0; j < n; ++j) {
    dvy_.select(nodes.sites_[j], nodes.nodes_[j]->dvy);
    dyaw_rate_.select(nodes.sites_[j], nodes.nodes_[j]->dyaw_rate);
  }
}

void GpIntervalModels::learn(const GpSample& sample) {
  if (!learning()) throw std::logic_error("GP interval models: learning is off");
  const AccelerationOutput target = gpResidualTarget(prior_, sample.input, sample.target);
  dvy_online_->offer(sample.input.data(), target(0));
  dyaw_rate_online_->offer(sample.input.data(), target(1));
  // Kept or already explained, the sample is data the plans may go near.
  const double vx = sample.input(kInputVx);
  if (std::isfinite(vx)) fastest_learnt_ = std::max(fastest_learnt_, vx);
}

double GpIntervalModels::vxMax() const {
  if (!settings_.speed_within_data) return std::numeric_limits<double>::infinity();
  const double offline = fastest_data_ + settings_.speed_margin_m_per_s;
  if (!learning()) return offline;
  return std::max(offline, fastest_learnt_ + settings_.online.speed_margin_m_per_s);
}

long GpIntervalModels::pointsAdded() const {
  return learning() ? dvy_online_->added() + dyaw_rate_online_->added() : 0;
}

long GpIntervalModels::pointsForgotten() const {
  return learning() ? dvy_online_->forgotten() + dyaw_rate_online_->forgotten() : 0;
}

long GpIntervalModels::pointsDiscounted() const {
  return learning() ? dvy_online_->discounted() + dyaw_rate_online_->discounted() : 0;
}

AccelerationOutput GpIntervalModels::predict(const AccelerationInput& input) {
  dvy_.select(input, probe_->dvy);
  dyaw_rate_.select(input, probe_->dyaw_rate);
  return probe_model_->evaluate(input);
}

GpIntervalModelsData::~GpIntervalModelsData() = default;

const GpIntervalModelsData& GpIntervalModelsData::of(const OcpData& data) {
  const auto* nodes = dynamic_cast<const GpIntervalModelsData*>(data.intervalModelsData());
  if (nodes == nullptr) throw std::invalid_argument("OCP data without GP interval models");
  return *nodes;
}

const std::vector<Eigen::Index>& GpIntervalModelsData::neighbours(int j, int output) const {
  const GpNodeModel& node = *nodes_.at(static_cast<std::size_t>(j));
  return output == 0 ? node.dvy.neighbours : node.dyaw_rate.neighbours;
}

long GpIntervalModelsData::factorisations() const {
  long total = 0;
  for (const auto& node : nodes_) {
    total += node->dvy.factorisations + node->dyaw_rate.factorisations;
  }
  return total;
}

}  // namespace kart
