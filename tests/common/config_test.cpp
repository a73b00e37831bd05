#include "common/config.h"

#include <gtest/gtest.h>

#include "tests/test_util/input_error_assertions.h"

namespace kart {
namespace {

struct Limits {
  double low = -1.0;
  double high = 1.0;
  template <class Visitor>
  void visit(Visitor& v) {
    v("low", low, "lower limit [m]");
    v("high", high, "upper limit [m]");
  }
};

enum class Shape { kRound, kSquare };

}  // namespace

template <>
struct EnumNames<Shape> {
  static constexpr std::pair<Shape, std::string_view> kValues[] = {{Shape::kRound, "round"},
                                                                   {Shape::kSquare, "square"}};
};

namespace {

struct Settings {
  Shape shape = Shape::kRound;
  double gain = 0.5;
  int steps = 80;
  bool enabled = true;
  std::string name = "indoor180";
  std::vector<double> weights = {1.0, 2.0};
  Limits limits;
  template <class Visitor>
  void visit(Visitor& v) {
    v("shape", shape, "round or square");
    v("gain", gain, "a gain [-]");
    v("steps", steps, "base steps");
    v("enabled", enabled, "");
    v("name", name, "track name");
    v("weights", weights, "cost weights");
    v("limits", limits, "bounds");
  }
};

void expectError(const std::string& yaml, int line, const std::string& key,
                 const std::string& words) {
  Settings settings;
  test::expectInputError([&] { readConfigText(yaml, "inline.yaml", settings); },
                         {"inline.yaml", line, key, words});
}

TEST(Config, ReadsGivenKeysAndKeepsDefaults) {
  Settings settings;
  readConfigText("gain: 2.5\nlimits:\n  high: 3\nweights: [4, 5, 6]\n", "inline.yaml", settings);
  EXPECT_EQ(settings.gain, 2.5);
  EXPECT_EQ(settings.steps, 80);
  EXPECT_EQ(settings.limits.high, 3.0);
  EXPECT_EQ(settings.limits.low, -1.0);
  EXPECT_EQ(settings.weights, (std::vector<double>{4, 5, 6}));
}

TEST(Config, RoundTripsThroughYaml) {
  Settings original;
  original.gain = 0.125;
  original.name = "flowing";
  original.limits.low = -7.5;
  original.enabled = false;
  original.shape = Shape::kSquare;
  const std::string text = configToYaml(original);
  EXPECT_NE(text.find("# a gain [-]"), std::string::npos) << text;
  EXPECT_NE(text.find("shape: square"), std::string::npos) << text;
  Settings again;
  readConfigText(text, "written.yaml", again);
  EXPECT_EQ(again.gain, 0.125);
  EXPECT_EQ(again.name, "flowing");
  EXPECT_EQ(again.limits.low, -7.5);
  EXPECT_FALSE(again.enabled);
  EXPECT_EQ(again.shape, Shape::kSquare);
}

TEST(Config, RefusesUnknownKeyByName) {
  expectError("gain: 1\ngian: 2\n", 2, "gian", "unknown key");
  expectError("limits:\n  low: 0\n  hihg: 2\n", 3, "limits.hihg", "unknown key");
}

TEST(Config, RefusesBadValues) {
  expectError("gain: fast\n", 1, "gain", "expected a number");
  expectError("gain: .nan\n", 1, "gain", "finite");
  expectError("steps: 2.5\n", 1, "steps", "expected an integer");
  expectError("enabled: maybe\n", 1, "enabled", "true or false");
  expectError("weights: 3\n", 1, "weights", "list of numbers");
  expectError("weights: [1, x]\n", 1, "weights[1]", "expected a number");
  expectError("limits: 3\n", 1, "limits", "expected a mapping");
  expectError("gain: 1\nshape: oval\n", 2, "shape", "must be round or square, not 'oval'");
  expectError("shape: [round]\n", 1, "shape", "expected a word");
  // Found by race_yaml_fuzz: a key that is a mapping threw yaml-cpp's own exception (exit 1).
  expectError("gain: 1\n{a: 1}: 2\n", 2, "", "a key must be a word");
  expectError("limits:\n  ? [1, 2]\n  : 3\n", 2, "limits", "a key must be a word");
}

TEST(EnumNames, NameParseAndList) {
  EXPECT_EQ(enumName(Shape::kSquare), "square");
  EXPECT_EQ(parseEnum<Shape>("round"), Shape::kRound);
  EXPECT_FALSE(parseEnum<Shape>("Round").has_value());
  EXPECT_EQ(enumNameList<Shape>(), "round or square");
}

TEST(Config, RefusesInvalidYamlAndNonMappings) {
  expectError("gain: [1,\n", 2, "", "not valid YAML");
  expectError("- 1\n- 2\n", 1, "", "expected a mapping");
}

TEST(Config, MissingFileIsAnInputError) {
  Settings settings;
  EXPECT_THROW(loadConfigFile("/no/such/config.yaml", settings), InputError);
}

}  // namespace
}  // namespace kart
