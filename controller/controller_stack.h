#pragma once
// One NMPC built from its settings: the reference line (optionally shifted), the prediction
// model (the nominal one, or a GP model file's: the SoD GP over the whole horizon, local GPs
// per shooting node, a grey box's nominal prior), the OCP, the solver (the RTI with Ipopt as
// its rescue, or Ipopt) and the NMPC loop, with the LbNMPC's nominal backup. The race, the
// data collection and the kart's ROS node all build their controller with it.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/enum_names.h"
#include "common/range.h"
#include "controller/gp_interval_models.h"
#include "controller/ipopt_solver.h"
#include "controller/nmpc.h"
#include "controller/ocp.h"
#include "controller/rti_solver.h"
#include "models/gp_model_file.h"
#include "models/nominal_model.h"
#include "models/prior_plus_gp.h"
#include "models/spatial_dynamics.h"
#include "tracks/reference_line.h"

namespace kart {

/// The prediction model an NMPC plans with.
enum class ControllerKind {
  kNominal,  ///< the nominal physics model of the kart file (NominalModel)
  kGp,       ///< the LbNMPC: a GP model file (black box, or grey box on the nominal model)
  /// The nominal model given the plant's own parameters (the simulator's mismatch applied
  /// to the model too): the best the planar physics model can do, the yardstick of every
  /// learned controller. Only a simulation knows its plant, so only races build it.
  kInformed,
};

template <>
struct EnumNames<ControllerKind> {
  static constexpr std::pair<ControllerKind, std::string_view> kValues[] = {
      {ControllerKind::kNominal, "nominal"},
      {ControllerKind::kGp, "gp"},
      {ControllerKind::kInformed, "informed"}};
};

/// The OCP solver of an NMPC.
enum class OcpSolverKind {
  /// The real-time iteration on the structured QP solver (two QPs a step for the nominal
  /// model, three for the GP; 40-100 times faster than Ipopt and as reliable on the studies).
  kRti,
  kIpopt,  ///< the full NLP solved every step (docs/controller.md)
};

template <>
struct EnumNames<OcpSolverKind> {
  static constexpr std::pair<OcpSolverKind, std::string_view> kValues[] = {
      {OcpSolverKind::kRti, "rti"}, {OcpSolverKind::kIpopt, "ipopt"}};
};

/// The settings of one NMPC: the top-level keys of a race config and of the kart node's
/// config alike (docs/formats.md).
struct ControllerSettings {
  /// The prediction model: the physics model, the LbNMPC on gp_model, or (races only) the
  /// physics model given the plant's parameters.
  ControllerKind controller = ControllerKind::kNominal;
  std::string gp_model;  ///< the kart-gp/1 model file of the gp controller
  OcpSolverKind solver = OcpSolverKind::kRti;
  IpoptSolverSettings ipopt;
  RtiSolverSettings rti;
  NmpcSettings nmpc;
  OcpSettings ocp;
  GpControllerSettings gp;        ///< how a GP model file is used (with one)
  double line_offset_m = 0.0;     ///< a constant lateral shift of the reference line, left positive
  double model_grip_scale = 1.0;  ///< scales the nominal model's tyre peaks D (belief only)

  template <class Visitor>
  void visit(Visitor& v) {
    v("controller", controller,
      "prediction model: nominal, gp (the LbNMPC on gp_model) or informed (races only: the "
      "nominal model given the plant's parameters)");
    v("gp_model", gp_model, "GP model file (kart-gp/1) of the gp controller");
    v("solver", solver, "OCP solver: rti (the real-time iteration) or ipopt");
    v("ipopt", ipopt, "");
    v("rti", rti, "");
    v("nmpc", nmpc, "");
    v("ocp", ocp, "");
    v("gp", gp, "how the gp controller uses the model");
    v("line_offset_m", line_offset_m, "constant lateral shift of the reference line [m]",
      Range{-100, 100});
    v("model_grip_scale", model_grip_scale, "scales the tyre peaks D the nominal model believes in",
      Range{0.1, 10});
  }
};

/// Throws InputError naming `source` and the field if the settings make no controller (the
/// gp controller without a model file among them).
void validateControllerSettings(const ControllerSettings& settings, const std::string& source);

/// Throws InputError(source, 0, "line_offset_m", ...) if `line` shifted sideways by
/// `offset_m` (left positive) leaves `track` anywhere (the offset is wider than the room the
/// line has).
void checkLineOffset(const Track& track, const ReferenceLine& line, double offset_m,
                     const std::string& source);

/// The model file the settings' controller plans with: settings.gp_model loaded for the gp
/// controller (InputError naming the file if it is missing or bad), none for the others.
std::optional<GpModelFile> loadControllerModel(const ControllerSettings& settings);

/// The controller. Holds references to the track, which must outlive it.
class ControllerStack {
 public:
  /// Wraps a solver of the stack (fault injection, instrumentation).
  using SolverWrapper = std::function<std::unique_ptr<OcpSolver>(std::unique_ptr<OcpSolver>)>;

  /// The NMPC of settings.controller: the LbNMPC on `gp` (loadControllerModel's; copied
  /// where needed), which the gp controller requires and the others refuse
  /// (std::invalid_argument), or the nominal NMPC on `params` (the informed controller's
  /// caller gives the plant's). `wrap`, if given, wraps each solver the stack makes (the
  /// NMPC's and its backup's). While the gp controller learns (gp.online.enabled) its OCP
  /// weighs the rear-grip penalty at least gp.online.rear_grip_weight, and the penalty
  /// counts the share of the rear grip estimated online (gp.online.grip), as does a grey
  /// box's prior with gp.online.grip_prior. Throws
  /// InputError for invalid settings.
  ControllerStack(const Track& track, const ReferenceLine& optimal, const KartParams& params,
                  const ControllerSettings& settings, const GpModelFile* gp,
                  const SolverWrapper& wrap = {});
  ControllerStack(const ControllerStack&) = delete;
  ControllerStack& operator=(const ControllerStack&) = delete;

  NmpcController& controller() { return controller_; }
  const NmpcController& controller() const { return controller_; }
  /// The OCP planned with (settings.ocp, the rear-grip weight raised while learning).
  const Ocp& ocp() const { return ocp_; }
  /// The gp controller's local GPs (null for the others).
  GpIntervalModels* intervalModels() { return interval_models_.get(); }
  const GpIntervalModels* intervalModels() const { return interval_models_.get(); }
  const ReferenceLine& line() const { return line_; }
  /// The online rear-grip estimate, or null (not learning, or gp.online.grip.memory 0).
  const RearGripEstimate* rearGripEstimate() const { return rear_grip_.get(); }
  /// The nominal model: the nominal controller's, a grey box's prior, the backup's.
  const NominalModel& nominalModel() const { return nominal_; }

 private:
  /// The model of the whole horizon: the nominal one, the SoD GP, or the nominal plus it.
  const AccelerationModel& wholeModel() const;

  ReferenceLine line_;
  NominalModel nominal_;             ///< the nominal controller's model, a grey box's prior
  std::unique_ptr<SodGpModel> sod_;  ///< the gp controller's SoD GP
  std::unique_ptr<PriorPlusGpModel> whole_gp_;         ///< the file's prior + sod_
  std::unique_ptr<GpIntervalModels> interval_models_;  ///< the gp controller's local GPs
  std::unique_ptr<OnlineLearner> learner_;             ///< with gp.online.enabled
  /// While the gp controller learns (and gp.online.grip.memory > 0): the rear grip the
  /// measurements show, which the OCPs' rear-grip penalty counts.
  std::unique_ptr<RearGripEstimate> rear_grip_;
  SpatialDynamics dynamics_;
  Ocp ocp_;
  std::unique_ptr<OcpSolver> solver_;
  NmpcController controller_;
  /// The gp controller's backup: the nominal model's OCP on the same grid, and its solver.
  std::unique_ptr<SpatialDynamics> backup_dynamics_;
  std::unique_ptr<Ocp> backup_ocp_;
  std::unique_ptr<OcpSolver> backup_solver_;
};

/// The solver a controller's settings name: the RTI with Ipopt as its rescue, or Ipopt.
std::unique_ptr<OcpSolver> makeOcpSolver(const ControllerSettings& settings);

}  // namespace kart
