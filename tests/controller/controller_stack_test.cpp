// The one assembly of every controller (race, experiments, kart_node): settings checked once,
// the model file loaded once, and a model file's prior composed in one place.

#include "controller/controller_stack.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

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
  ControllerSettings gp_settings;
  gp_settings.controller = ControllerKind::kGp;
  gp_settings.gp_model = kModelFile;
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

}  // namespace
}  // namespace kart
