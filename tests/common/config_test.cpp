#include "common/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "tests/test_util/input_error_assertions.h"

namespace kart {
namespace {

struct Limits {
  double low = -1.0;
  double high = 1.0;
  template <class Visitor>
  void visit(Visitor& v) {
    v("low", low, "lower limit [m]", Range{-10, 10});
    v("high", high, "upper limit [m]", Range{-10, 10});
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
    v("gain", gain, "a gain [-]", Range::above(0, 1e6));
    v("steps", steps, "base steps", Range{1, 500});
    v("enabled", enabled, "");
    v("name", name, "track name");
    v("weights", weights, "cost weights", Range{0, 100});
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
  expectError("gain: 1\ngain: 2\n", 2, "gain", "given twice (first on line 1)");
  expectError("limits:\n  low: 0\n  low: 1\n", 3, "limits.low", "given twice");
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

TEST(Range, ContainsPrintsAndRefuses) {
  const Range closed{0, 100};
  const Range open = Range::above(0, 1e6);
  EXPECT_TRUE(closed.contains(0.0));
  EXPECT_TRUE(closed.contains(100.0));
  EXPECT_FALSE(closed.contains(100.5));
  EXPECT_FALSE(open.contains(0.0));
  EXPECT_TRUE(open.contains(1e-300));
  EXPECT_FALSE(closed.contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(open.contains(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(closed.text(), "[0, 100]");
  EXPECT_EQ(open.text(), "(0, 1000000]");
  EXPECT_EQ((Range{0.2, 50}.text()), "[0.2, 50]");
  // No 309-digit expansions: huge and tiny values in six significant digits.
  EXPECT_EQ(closed.refusal(1e300), "must be in [0, 100], not 1e+300");
  EXPECT_EQ(closed.refusal(-1e-6), "must be in [0, 100], not -1e-06");
  EXPECT_EQ(closed.refusal(std::numeric_limits<double>::quiet_NaN()),
            "must be in [0, 100], not nan");
}

TEST(Config, RefusesValuesOutsideTheirRangeWithTheLine) {
  expectError("steps: 0\n", 1, "steps", "must be in [1, 500], not 0");
  expectError("gain: 1\nlimits:\n  high: 11\n", 3, "limits.high", "must be in [-10, 10], not 11");
  expectError("weights: [1, 200]\n", 1, "weights[1]", "must be in [0, 100], not 200");
  expectError("gain: 0\n", 1, "gain", "must be in (0, 1000000], not 0");
}

TEST(Config, WrittenYamlStatesEachRange) {
  const std::string text = configToYaml(Settings{});
  EXPECT_NE(text.find("# a gain [-]; in (0, 1000000]"), std::string::npos) << text;
  EXPECT_NE(text.find("# lower limit [m]; in [-10, 10]"), std::string::npos) << text;
  EXPECT_EQ(declaredRange<Settings>("steps").text(), "[1, 500]");
  EXPECT_EQ(declaredRange<Settings>("limits.low").text(), "[-10, 10]");
  EXPECT_THROW(declaredRange<Settings>("name"), std::logic_error);
}

TEST(Config, CheckRangesFindsAValueSetInCodeAndTheFileGivesItsLine) {
  Settings settings;
  settings.limits.low = -20.0;
  test::expectInputError([&] { checkRanges(settings, "code"); },
                         {"code", 0, "limits.low", "must be in [-10, 10], not -20"});
  settings.limits.low = 0.0;
  settings.weights = {1.0, -1.0};
  test::expectInputError([&] { checkRanges(settings, "code"); },
                         {"code", 0, "weights[1]", "must be in [0, 100], not -1"});
  // A check run after reading knows the key but not its line: withYamlLine finds it.
  const std::string path = ::testing::TempDir() + "/config_test_lines.yaml";
  std::ofstream(path) << "gain: 1\nlimits:\n  low: 2\n  high: 1\nweights: [1, 2]\n";
  const InputError found = withYamlLine(InputError(path, 0, "limits.high", "below low"));
  EXPECT_EQ(found.line(), 4);
  EXPECT_EQ(withYamlLine(InputError(path, 0, "weights[1]", "x")).line(), 5);
  EXPECT_EQ(withYamlLine(InputError(path, 0, "limits.none", "x")).line(), 0);
  EXPECT_EQ(withYamlLine(InputError("not a file", 0, "gain", "x")).line(), 0);
  std::filesystem::remove(path);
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

TEST(Config, AMissingFileOrADirectoryIsAnInputError) {
  Settings settings;
  test::expectInputError([&] { loadConfigFile("/no/such/config.yaml", settings); },
                         {"/no/such/config.yaml", 0, "", "cannot open file: no such file"});
  const std::string dir = ::testing::TempDir();
  test::expectInputError([&] { loadConfigFile(dir, settings); },
                         {dir, 0, "", "cannot open file: is a directory, not a file"});
}

}  // namespace
}  // namespace kart
