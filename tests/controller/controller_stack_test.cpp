// The one assembly of every controller (race, experiments, kart_node): settings checked once,
// the model file loaded once, and a model file's prior composed in one place.

#include "controller/controller_stack.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include "controller/costs/rear_grip.h"
#include "models/online_gp.h"
#include "tests/controller/learning_drive.h"
#include "tests/test_util/input_error_assertions.h"
#include "tracks/min_curvature.h"
#include "tracks/track.h"

namespace kart {
namespace {

const std::string kModelFile = std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json";

struct Indoor {
  Track track = loadTrack(std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv");
  ReferenceLine line = computeMinCurvatureLine(track, MinCurvatureSettings{}).line;
};

/// The gp controller's settings on the shipped model.
ControllerSettings gpSettings() {
  ControllerSettings settings;
  settings.controller = ControllerKind::kGp;
  settings.gp_model = kModelFile;
  return settings;
}

TEST(ControllerSettings, TheGpControllerNeedsItsModelFile) {
  ControllerSettings settings;
  settings.controller = ControllerKind::kGp;
  test::expectInputError([&] { validateControllerSettings(settings, "node.yaml"); },
                         {"node.yaml", 0, "gp_model", "needs a GP model file"});
  EXPECT_FALSE(loadControllerModel(ControllerSettings{}).has_value());
  settings.gp_model = kModelFile;
  EXPECT_TRUE(loadControllerModel(settings).has_value());
}

TEST(ControllerStack, BuildsTheModelItsSettingsNameAndRefusesAnother) {
  const Indoor indoor;
  const ControllerSettings gp_settings = gpSettings();
  GpModelFile model = *loadControllerModel(gp_settings);
  EXPECT_THROW(ControllerStack(indoor.track, indoor.line, KartParams{}, gp_settings, nullptr),
               std::invalid_argument);
  EXPECT_THROW(
      ControllerStack(indoor.track, indoor.line, KartParams{}, ControllerSettings{}, &model),
      std::invalid_argument);

  const ControllerStack nominal(indoor.track, indoor.line, KartParams{}, ControllerSettings{},
                                nullptr);
  EXPECT_EQ(nominal.intervalModels(), nullptr);
  EXPECT_EQ(nominal.ocp().dynamics().model().name(), "nominal");

  model.prior = GpPrior::kZero;
  const ControllerStack black(indoor.track, indoor.line, KartParams{}, gp_settings, &model);
  EXPECT_EQ(black.ocp().dynamics().model().name(), "gp-sod");
  model.prior = GpPrior::kNominal;
  const ControllerStack grey(indoor.track, indoor.line, KartParams{}, gp_settings, &model);
  EXPECT_EQ(grey.ocp().dynamics().model().name(), "nominal+gp-sod");
  ASSERT_NE(grey.intervalModels(), nullptr);
  EXPECT_FALSE(grey.intervalModels()->learning());  // learning is off by default
}

TEST(ControllerStack, TheLbNmpcPlansNoFasterThanItsDataAndFollowsWhatItLearns) {
  const Indoor indoor;
  ControllerSettings settings = gpSettings();
  const GpModelFile model = *loadControllerModel(settings);
  const double fastest = fastestDataSpeed(model);
  ASSERT_LT(fastest + 1.0, settings.ocp.bounds.vx_max);  // the cap, not the OCP's bound, binds

  const ControllerStack fixed(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_DOUBLE_EQ(fixed.ocp().stateBounds().upper(kVx), fastest);
  ASSERT_EQ(fixed.ocp().speedLimit(), static_cast<const SpeedLimit*>(fixed.intervalModels()));

  // Learning, the cap is the data's until the kart has driven within the exploration margin
  // of it, then that margin above the fastest sample.
  settings.gp.online.enabled = true;
  ControllerStack learning(indoor.track, indoor.line, KartParams{}, settings, &model);
  const double margin = settings.gp.online.speed_margin_m_per_s;
  ASSERT_GT(margin, 0.2);
  const auto learnAt = [&](double vx) {
    GpSample sample;
    sample.input << vx, 0.1, 0.2, 0.5, 0.05, 0.0;
    sample.target << 0.3, 0.4;
    learning.intervalModels()->learn(sample);
  };
  EXPECT_DOUBLE_EQ(learning.ocp().stateBounds().upper(kVx), fastest);
  learnAt(fastest - margin - 0.1);
  EXPECT_DOUBLE_EQ(learning.ocp().stateBounds().upper(kVx), fastest);
  learnAt(fastest - 0.1);
  EXPECT_DOUBLE_EQ(learning.ocp().stateBounds().upper(kVx), fastest - 0.1 + margin);
  learnAt(fastest + 1.0);
  EXPECT_DOUBLE_EQ(learning.intervalModels()->fastestLearntSpeed(), fastest + 1.0);
  EXPECT_DOUBLE_EQ(learning.ocp().stateBounds().upper(kVx), fastest + 1.0 + margin);
  learnAt(fastest);  // a slower sample lowers nothing
  EXPECT_DOUBLE_EQ(learning.ocp().stateBounds().upper(kVx), fastest + 1.0 + margin);

  settings.gp.speed_within_data = false;  // the paper's: the OCP's bound alone
  const ControllerStack uncapped(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_DOUBLE_EQ(uncapped.ocp().stateBounds().upper(kVx), settings.ocp.bounds.vx_max);
}

TEST(ControllerStack, WhileTheLbNmpcLearnsItPlansOffTheRearTyresLimitItMeasures) {
  const Indoor indoor;
  ControllerSettings settings = gpSettings();
  const GpModelFile model = *loadControllerModel(settings);
  const OcpWeights paper;  // the paper's cost: no rear-grip penalty
  ASSERT_EQ(paper.rear_grip, 0.0);
  const OnlineGpSettings online;
  ASSERT_GT(online.rear_grip_weight, 0.0);

  const ControllerStack fixed(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_FALSE(fixed.ocp().costTerm<RearGripTerm>() != nullptr);
  EXPECT_EQ(fixed.rearGripEstimate(), nullptr);

  settings.gp.online.enabled = true;
  const ControllerStack learning(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_EQ(learning.ocp().settings().weights.rear_grip, online.rear_grip_weight);
  EXPECT_EQ(learning.ocp().settings().weights.d_steer, paper.d_steer);  // the others as set
  // The penalty counts the grip the measurements show: all of it before the first.
  ASSERT_NE(learning.rearGripEstimate(), nullptr);
  ASSERT_NE(learning.ocp().costTerm<RearGripTerm>(), nullptr);
  EXPECT_EQ(learning.ocp().costTerm<RearGripTerm>()->share(), 1.0);
  settings.gp.online.grip.memory = 0;  // no estimate: always all of it
  EXPECT_EQ(
      ControllerStack(indoor.track, indoor.line, KartParams{}, settings, &model).rearGripEstimate(),
      nullptr);
  settings.gp.online.grip = online.grip;

  settings.ocp.weights.rear_grip = 3.0 * online.rear_grip_weight;  // a stiffer one stays
  const ControllerStack stiffer(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_EQ(stiffer.ocp().settings().weights.rear_grip, 3.0 * online.rear_grip_weight);

  settings.ocp.weights = paper;
  settings.gp.online.rear_grip_weight = 0.0;  // learning with the OCP's own cost
  const ControllerStack own(indoor.track, indoor.line, KartParams{}, settings, &model);
  EXPECT_FALSE(own.ocp().costTerm<RearGripTerm>() != nullptr);

  settings.controller = ControllerKind::kNominal;  // no GP, nothing learns
  settings.gp.online = online;
  settings.gp.online.enabled = true;
  const ControllerStack nominal(indoor.track, indoor.line, KartParams{}, settings, nullptr);
  EXPECT_FALSE(nominal.ocp().costTerm<RearGripTerm>() != nullptr);
}

TEST(ControllerStack, WithGripPriorAGreyBoxsPriorHasTheRearGripMeasured) {
  const Indoor indoor;
  ControllerSettings settings = gpSettings();
  GpModelFile model = *loadControllerModel(settings);
  model.prior = GpPrior::kNominal;
  settings.gp.online.enabled = true;
  KartParams worn;  // the plant: the rear tyres at 80 % of the kart's
  worn.tyre_rear.d *= 0.8;
  const NominalModel plant(worn);
  const auto drive = [&](ControllerStack& stack) {
    test::Drive turns;  // alternating turns at 8-10 m/s
    turns.physics = &plant;
    for (int k = 0; k < 400; ++k) {
      stack.controller().learner()->step(turns.step(k), turns.command(k - 1),
                                         std::chrono::steady_clock::now());
    }
  };
  ControllerStack parameters(indoor.track, indoor.line, KartParams{}, settings, &model);
  drive(parameters);
  ASSERT_NE(parameters.rearGripEstimate(), nullptr);
  EXPECT_LT(parameters.rearGripEstimate()->share(), 0.9);     // measured
  EXPECT_EQ(parameters.nominalModel().rearGripShare(), 1.0);  // but not in the prior

  settings.gp.online.grip_prior = true;
  ControllerStack measured(indoor.track, indoor.line, KartParams{}, settings, &model);
  drive(measured);
  EXPECT_LT(measured.rearGripEstimate()->share(), 0.9);
  EXPECT_EQ(measured.nominalModel().rearGripShare(), measured.rearGripEstimate()->share());

  model.prior = GpPrior::kZero;  // a black box has no prior to tell
  ControllerStack black(indoor.track, indoor.line, KartParams{}, settings, &model);
  drive(black);
  EXPECT_LT(black.rearGripEstimate()->share(), 0.9);
  EXPECT_EQ(black.nominalModel().rearGripShare(), 1.0);
}

}  // namespace
}  // namespace kart
