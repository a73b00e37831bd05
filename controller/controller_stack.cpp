#include "controller/controller_stack.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "common/config.h"
#include "common/input_error.h"

namespace kart {
namespace {

KartParams believedParams(KartParams params, double grip_scale) {
  params.tyre_front.d *= grip_scale;
  params.tyre_rear.d *= grip_scale;
  return params;
}

ReferenceLine shiftedLine(const Track& track, const ReferenceLine& line, double offset) {
  if (offset == 0.0) return line;
  checkLineOffset(track, line, offset, "controller settings");
  std::vector<double> offsets;
  for (const double s : line.arcLengths()) offsets.push_back(line.lateralOffset(s) + offset);
  return ReferenceLine(track, line.arcLengths(), offsets);
}

/// `settings`, once valid and given the model their controller needs.
const ControllerSettings& checked(const ControllerSettings& settings, const GpModelFile* gp) {
  validateControllerSettings(settings, "controller settings");
  if ((settings.controller == ControllerKind::kGp) != (gp != nullptr)) {
    throw std::invalid_argument(gp ? "controller stack: a GP model for a physics-model controller"
                                   : "controller stack: the gp controller without its GP model");
  }
  return settings;
}

/// The OCP the controller plans with: `settings.ocp`, with the rear-grip weight raised to
/// the online learner's while a GP learns.
OcpSettings plannedOcpSettings(const ControllerSettings& settings, const GpModelFile* gp) {
  OcpSettings ocp = settings.ocp;
  if (gp != nullptr && settings.gp.online.enabled) {
    ocp.weights.rear_grip = std::max(ocp.weights.rear_grip, settings.gp.online.rear_grip_weight);
  }
  return ocp;
}

/// The online rear-grip estimate of a learning gp controller, on the kart's parameters.
std::unique_ptr<RearGripEstimate> learntRearGrip(const ControllerSettings& settings,
                                                 const GpModelFile* gp, const KartParams& params) {
  if (gp == nullptr || !settings.gp.online.enabled || settings.gp.online.grip.memory == 0) {
    return nullptr;
  }
  return std::make_unique<RearGripEstimate>(params, settings.gp.online.grip);
}

}  // namespace

void validateControllerSettings(const ControllerSettings& settings, const std::string& source) {
  checkRanges(settings, source);
  withKeyPrefix("ocp", [&] { validateOcpSettings(settings.ocp, source); });
  withKeyPrefix("gp", [&] { validateGpControllerSettings(settings.gp, source); });
  if (settings.controller == ControllerKind::kGp && settings.gp_model.empty()) {
    throw InputError(source, 0, "gp_model", "the gp controller needs a GP model file (--gp)");
  }
}

void checkLineOffset(const Track& track, const ReferenceLine& line, double offset_m,
                     const std::string& source) {
  for (const double s : line.arcLengths()) {
    const double e_y = line.lateralOffset(s) + offset_m;
    if (e_y > track.widthLeft(s) || -e_y > track.widthRight(s)) {
      throw InputError(source, 0, "line_offset_m",
                       Range::number(offset_m) +
                           " m moves the reference line off the track at s = " +
                           Range::number(std::round(s)) + " m");
    }
  }
}

std::optional<GpModelFile> loadControllerModel(const ControllerSettings& settings) {
  if (settings.controller != ControllerKind::kGp) return std::nullopt;
  return loadGpModel(settings.gp_model);
}

std::unique_ptr<OcpSolver> makeOcpSolver(const ControllerSettings& settings) {
  if (settings.solver == OcpSolverKind::kRti) {
    return std::make_unique<RtiOcpSolver>(settings.rti,
                                          std::make_unique<IpoptOcpSolver>(settings.ipopt));
  }
  return std::make_unique<IpoptOcpSolver>(settings.ipopt);
}

ControllerStack::ControllerStack(const Track& track, const ReferenceLine& optimal,
                                 const KartParams& params, const ControllerSettings& settings,
                                 const GpModelFile* gp, const SolverWrapper& wrap)
    : line_(shiftedLine(track, optimal, checked(settings, gp).line_offset_m)),
      nominal_(believedParams(params, settings.model_grip_scale)),
      sod_(gp ? std::make_unique<SodGpModel>(*gp) : nullptr),
      whole_gp_(gp ? std::make_unique<PriorPlusGpModel>(gpPriorModel(gp->prior, nominal_), *sod_)
                   : nullptr),
      interval_models_(gp ? std::make_unique<GpIntervalModels>(*gp, settings.gp, &nominal_)
                          : nullptr),
      rear_grip_(learntRearGrip(settings, gp, params)),
      dynamics_(wholeModel(), track),
      ocp_(plannedOcpSettings(settings, gp), dynamics_, line_, params,
           OcpOptions{.interval_models = interval_models_.get(),
                      .penalty = gp ? gpUncertaintyPenalty(*gp, settings.gp) : UncertaintyPenalty{},
                      .speed_limit = interval_models_.get(),
                      .rear_grip = rear_grip_.get()}),
      solver_(wrap ? wrap(makeOcpSolver(settings)) : makeOcpSolver(settings)),
      controller_(settings.nmpc, ocp_, *solver_, params) {
  solver_->reserve(ocp_);  // no sizing inside the loop's first step
  if (interval_models_ && interval_models_->learning()) {
    const bool grip_prior = settings.gp.online.grip_prior && gp->prior == GpPrior::kNominal;
    learner_ =
        std::make_unique<OnlineLearner>(*interval_models_, settings.gp.online, rear_grip_.get(),
                                        TargetSmoothing{}, grip_prior ? &nominal_ : nullptr);
    controller_.setLearner(*learner_);
  }
  if (gp && settings.gp.nominal_backup) {
    backup_dynamics_ = std::make_unique<SpatialDynamics>(nominal_, track);
    // The same speed cap: a backup plan may not leave where the GP's plans go.
    backup_ocp_ = std::make_unique<Ocp>(
        ocp_.settings(), *backup_dynamics_, line_, params,
        OcpOptions{.speed_limit = interval_models_.get(), .rear_grip = rear_grip_.get()});
    backup_solver_ = wrap ? wrap(makeOcpSolver(settings)) : makeOcpSolver(settings);
    backup_solver_->reserve(*backup_ocp_);
    controller_.setBackup(*backup_ocp_, *backup_solver_);
  }
}

const AccelerationModel& ControllerStack::wholeModel() const {
  if (whole_gp_) return *whole_gp_;
  return nominal_;
}

}  // namespace kart
