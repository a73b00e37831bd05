#pragma once
// The LbNMPC's prediction model (docs/method.md, steps 4 and 5): the GP model file inside the
// OCP. In "nn" mode every shooting node j has its own local GPs: before each solve, node
// j's x_gp is taken from the initial guess (the previous plan shifted, or the cold start),
// its T_NN nearest SoD points are selected per output and the local GPs on them are
// factorised (only if the set changed); the solver then evaluates those GPs wherever its
// iterate goes along interval j. In "sod" mode every interval uses the GP on the whole SoD
// set (for comparison). dvx/dt = acc_cmd in both (the spatial dynamics).

#include <memory>
#include <string>
#include <vector>

#include "common/enum_names.h"
#include "common/range.h"
#include "controller/ocp.h"
#include "models/causal_targets.h"
#include "models/gp_model_file.h"
#include "models/online_gp.h"
#include "models/prior_plus_gp.h"

namespace kart {

/// Where a GP is taken to have data (docs/gp.md's coverage): a posterior std within this many
/// of its sigma_n above the std it has on its data (GpOutputModel::data_std).
inline constexpr double kCoverageNoiseMultiple = 2.0;

/// The cautious LbNMPC's penalty on the GP's uncertainty along the plan (Ocp's
/// UncertaintyPenalty): a soft bound on each output's posterior std at each node.
struct CautiousSettings {
  /// [1/m] per sigma_n^2 of excess; 0: off (the paper's LbNMPC). The default is chosen on
  /// the learning campaign (docs/gp.md).
  double weight = 0.1;
  /// The std allowed free of cost: the model's data_std plus this many of its sigma_n (by
  /// default the coverage measure's bound, kCoverageNoiseMultiple).
  double noise_multiple = kCoverageNoiseMultiple;

  template <class Visitor>
  void visit(Visitor& v) {
    v("weight", weight,
      "cost per metre of a std sigma_n above its bound [1/m]; 0: off (the paper's)", Range{0, 1e6});
    v("noise_multiple", noise_multiple,
      "the bound: the data's std plus this many sigma_n of the model [-]", Range{0, 100});
  }
};

/// Where the LbNMPC's GPs take their points.
enum class GpMode {
  kNearestNeighbour,  ///< local GPs per shooting node on their T_NN nearest points (the paper's)
  kSubsetOfData,      ///< the GP on the whole SoD set at every node
};

template <>
struct EnumNames<GpMode> {
  static constexpr std::pair<GpMode, std::string_view> kValues[] = {
      {GpMode::kNearestNeighbour, "nn"}, {GpMode::kSubsetOfData, "sod"}};
};

/// How the LbNMPC uses the GP model file.
struct GpControllerSettings {
  GpMode mode = GpMode::kNearestNeighbour;
  int t_nn_dvy = 0;        ///< neighbours of the dvy GP; 0: the model file's (30 by default)
  int t_nn_dyaw_rate = 0;  ///< same for d yaw_rate/dt; 0: the file's (50 by default)
  /// Plans no faster than the fastest vx in the model's data (its SoD inputs): beyond it a
  /// GP only extrapolates, and a faster plan is one the kart cannot drive (docs/gp.md).
  bool speed_within_data = true;
  /// With speed_within_data: the cap this far above the data's fastest vx [m/s] (an
  /// exploring driver's margin; 0 when racing).
  double speed_margin_m_per_s = 0.0;
  /// A step whose solve fails is planned with the nominal model instead (from the same warm
  /// start), rather than by replaying the last plan (NmpcController::setBackup).
  bool nominal_backup = true;
  CautiousSettings cautious;  ///< the plan kept where the GP has data (ours)
  OnlineGpSettings online;    ///< learning while driving (nn mode; off by default)

  template <class Visitor>
  void visit(Visitor& v) {
    v("mode", mode, "nn (local GPs per shooting node, the paper's) or sod (the SoD GP)");
    v("t_nn_dvy", t_nn_dvy, "T_NN of dvy/dt; 0: the model file's", Range{0, 1000});
    v("t_nn_dyaw_rate", t_nn_dyaw_rate, "T_NN of d yaw_rate/dt; 0: the model file's",
      Range{0, 1000});
    v("speed_within_data", speed_within_data,
      "cap the OCP's vx_max at the fastest vx of the model's data (ours; false: the paper's)");
    v("speed_margin_m_per_s", speed_margin_m_per_s,
      "that cap this far above the data's fastest vx (exploration) [m/s]", Range{0, 50});
    v("nominal_backup", nominal_backup,
      "plan a step whose solve fails with the nominal model (ours; false: the paper's)");
    v("cautious", cautious, "the plan kept where the GP's std is low (ours)");
    v("online", online, "learning while driving: the local GPs gain data (nn mode)");
  }
};

/// The fastest vx among the SoD inputs of both outputs of `model` [m/s].
double fastestDataSpeed(const GpModelFile& model);

/// Per output, the std below which the model has data: data_std + kCoverageNoiseMultiple
/// sigma_n.
AccelerationOutput gpCoverageBound(const GpModelFile& model);

/// The uncertainty penalty the LbNMPC plans with: settings.cautious's weight, each output's
/// bound its data_std plus noise_multiple times its sigma_n, in units of its sigma_n.
UncertaintyPenalty gpUncertaintyPenalty(const GpModelFile& model,
                                        const GpControllerSettings& settings);

/// Throws InputError naming `source` and the field for settings that make no GP controller.
void validateGpControllerSettings(const GpControllerSettings& settings, const std::string& source);

/// The local GPs of one shooting node (GpIntervalModels' own, defined with it).
class GpNodeModel;

/// The per-solve state of GpIntervalModels: each node's local GPs, their neighbour sets
/// selected at the node's site and factorised.
class GpIntervalModelsData final : public IntervalModelsData {
 public:
  ~GpIntervalModelsData() override;
  /// The data of `data`'s interval models. Throws std::invalid_argument if they are not
  /// GpIntervalModels.
  static const GpIntervalModelsData& of(const OcpData& data);

  /// Node j's current neighbour set (SoD row indices, sorted) of output 0 (dvy) or 1
  /// (d yaw_rate); empty in sod mode or before the first prepare().
  const std::vector<Eigen::Index>& neighbours(int j, int output) const;
  /// Local GPs factorised so far (a node whose set did not change costs none).
  long factorisations() const;
  /// The sites of the last prepare(), one per interval.
  const std::vector<AccelerationInput>& sites() const { return sites_; }

 private:
  friend class GpIntervalModels;
  std::vector<std::unique_ptr<GpNodeModel>> nodes_;
  std::vector<std::unique_ptr<PriorPlusGpModel>> models_;  ///< the prior + node j
  std::vector<AccelerationInput> sites_;
};

/// The GP models of an OCP's intervals: the model file's GPs, their prior and (online) the
/// dictionaries they learn into. What follows the trajectory lives in their data
/// (GpIntervalModelsData). As a SpeedLimit, the plans' speed cap: with
/// settings.speed_within_data, the fastest vx of the file's SoD inputs (fastestDataSpeed) plus
/// speed_margin_m_per_s or, if higher, the fastest vx of the samples learnt plus
/// online.speed_margin_m_per_s; without, none (infinity). Not thread-safe while it learns.
class GpIntervalModels final : public IntervalModels, public SpeedLimit {
 public:
  /// `prior`: the nominal model a grey-box file (prior "nominal") adds its GPs to; it must
  /// outlive this and is required for such a file (std::invalid_argument otherwise) and
  /// ignored for a black-box one. Throws InputError for invalid settings.
  GpIntervalModels(const GpModelFile& model, const GpControllerSettings& settings,
                   const AccelerationModel* prior = nullptr);
  ~GpIntervalModels() override;
  GpIntervalModels(const GpIntervalModels&) = delete;
  GpIntervalModels& operator=(const GpIntervalModels&) = delete;

  std::unique_ptr<IntervalModelsData> createData(int intervals) const override {
    return createNodes(intervals);
  }
  /// createData() with its type: the local GPs of `intervals` nodes, their memory reserved.
  std::unique_ptr<GpIntervalModelsData> createNodes(int intervals) const;
  const AccelerationModel& intervalModel(const IntervalModelsData& data, int j) const override;
  /// nn mode: selects node j's neighbour sets at accelerationInputOf(guess.x[j]).
  void prepare(const OcpTrajectory& guess, IntervalModelsData& data) const override;
  bool hasUncertainty() const override { return true; }

  /// Whether the GPs learn online (settings.online.enabled).
  bool learning() const { return dvy_online_ != nullptr; }
  /// Offers `sample` (its targets the accelerations: a grey box learns their residual of the
  /// prior) to both outputs' dictionaries; every data's nodes see it at their next
  /// prepare(). Requires learning(). Allocates nothing.
  void learn(const GpSample& sample);
  /// Points the online learning added, forgot and discounted, both outputs together.
  long pointsAdded() const;
  long pointsForgotten() const;
  long pointsDiscounted() const;
  /// The model's prediction at `input` now (the local GPs at it, plus the prior for a grey
  /// box), for the one-step check of learning; not for the solver's nodes.
  AccelerationOutput predict(const AccelerationInput& input);

  const GpControllerSettings& settings() const { return settings_; }
  /// The speed cap [m/s]: see the class comment.
  double vxMax() const override;
  /// The fastest vx of the samples learnt so far [m/s]; 0 before the first.
  double fastestLearntSpeed() const { return fastest_learnt_; }

 private:
  GpControllerSettings settings_;
  const AccelerationModel* prior_;  ///< the file's prior (gpPriorModel); null for a black box
  SodGpModel sod_;
  PriorPlusGpModel sod_model_;  ///< the prior + sod_
  NearestNeighbourGp dvy_, dyaw_rate_;
  std::unique_ptr<OnlineGp> dvy_online_, dyaw_rate_online_;  ///< null: fixed data
  std::unique_ptr<GpNodeModel> probe_;                       ///< predict()'s local GPs
  std::unique_ptr<PriorPlusGpModel> probe_model_;            ///< the prior + probe_
  double fastest_data_;                                      ///< fastestDataSpeed() of the file
  double fastest_learnt_ = 0.0;                              ///< fastestLearntSpeed()
};

}  // namespace kart
