#include "controller/controller_stack.h"

#include <vector>

namespace kart {
namespace {

KartParams believedParams(KartParams params, double grip_scale) {
  params.tyre_front.d *= grip_scale;
  params.tyre_rear.d *= grip_scale;
  return params;
}

ReferenceLine shiftedLine(const Track& track, const ReferenceLine& line, double offset) {
  if (offset == 0.0) return line;
  std::vector<double> offsets;
  for (const double s : line.arcLengths()) offsets.push_back(line.lateralOffset(s) + offset);
  return ReferenceLine(track, line.arcLengths(), offsets);
}

}  // namespace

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
    : line_(shiftedLine(track, optimal, settings.line_offset_m)),
      nominal_(believedParams(params, settings.model_grip_scale)),
      sod_(gp ? std::make_unique<SodGpModel>(*gp) : nullptr),
      grey_sod_(gp && gp->prior == GpPrior::kNominal
                    ? std::make_unique<GreyBoxModel>(nominal_, *sod_)
                    : nullptr),
      interval_models_(gp ? std::make_unique<GpIntervalModels>(
                                *gp, settings.gp, Ocp::intervalCount(settings.ocp), &nominal_)
                          : nullptr),
      dynamics_(wholeModel(), track),
      ocp_(gp ? gpOcpSettings(settings.ocp, *gp, settings.gp) : settings.ocp, dynamics_, line_,
           params, interval_models_.get(),
           gp ? gpUncertaintyPenalty(*gp, settings.gp) : UncertaintyPenalty{}),
      solver_(wrap ? wrap(makeOcpSolver(settings)) : makeOcpSolver(settings)),
      controller_(settings.nmpc, ocp_, *solver_, params) {
  solver_->reserve(ocp_);  // no sizing inside the loop's first step
  if (interval_models_ && interval_models_->learning()) {
    learner_ = std::make_unique<OnlineLearner>(*interval_models_, settings.gp.online);
    controller_.setLearner(*learner_);
  }
  if (gp && settings.gp.nominal_backup) {
    backup_dynamics_ = std::make_unique<SpatialDynamics>(nominal_, track);
    backup_ocp_ = std::make_unique<Ocp>(ocp_.settings(), *backup_dynamics_, line_, params);
    backup_solver_ = wrap ? wrap(makeOcpSolver(settings)) : makeOcpSolver(settings);
    backup_solver_->reserve(*backup_ocp_);
    controller_.setBackup(*backup_ocp_, *backup_solver_);
  }
}

const AccelerationModel& ControllerStack::wholeModel() const {
  if (grey_sod_) return *grey_sod_;
  if (sod_) return *sod_;
  return nominal_;
}

}  // namespace kart
