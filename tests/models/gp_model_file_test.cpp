// The kart-gp/1 model file: a round trip, every malformed file's clear error, and the GP
// acceleration models made from it (Jacobians against finite differences, the NN model
// equal to the SoD model when it takes every point).

#include "models/gp_model_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "common/finite_difference.h"
#include "models/nominal_model.h"
#include "models/prior_plus_gp.h"
#include "tests/test_util/input_error_assertions.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/test_util/temporary_path.h"

namespace kart {
namespace {

using test::temporaryPath;

GpOutputModel output(unsigned seed, int t_nn) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd x(25, 6);
  Eigen::VectorXd y(25);
  for (int i = 0; i < 25; ++i) {
    for (int j = 0; j < 6; ++j) x(i, j) = uniform(random);
    y(i) = x(i, 0) - 2.0 * x(i, 1) * x(i, 4);
  }
  Eigen::VectorXd l(6);
  l << 0.9, 1.1, 1.3, 0.7, 1.5, 1.0;
  return makeGpOutputModel(x, y, {l, 1.5, 0.2}, 0.1, t_nn);
}

GpModelFile model(int t_nn = 25) {
  GpModelFile m;
  m.dvy = output(1, t_nn);
  m.dyaw_rate = output(2, t_nn);
  m.extra["provenance"] = "test";
  return m;
}

TEST(GpModelFile, RoundTripsThroughJson) {
  const std::string path = temporaryPath("kart_gp_roundtrip.json");
  const GpModelFile original = model();
  saveGpModel(path, original);
  const GpModelFile loaded = loadGpModel(path);
  EXPECT_TRUE(test::compareMatrices(loaded.dvy.sod_inputs, original.dvy.sod_inputs, 1e-15));
  EXPECT_TRUE(test::compareMatrices(loaded.dyaw_rate.alpha, original.dyaw_rate.alpha, 1e-12));
  EXPECT_EQ(loaded.dvy.hyper.noise_std, original.dvy.hyper.noise_std);
  EXPECT_EQ(loaded.extra["provenance"], "test");
  EXPECT_EQ(loaded.prior, GpPrior::kZero);
  std::filesystem::remove(path);
}

/// Writes `model` with `edit` applied to its JSON and expects that field's error.
void expectBroken(const std::function<void(nlohmann::json&)>& edit, const std::string& field,
                  const std::string& words) {
  nlohmann::json document = gpModelJson(model());
  edit(document);
  const std::string path = temporaryPath("kart_gp_broken.json");
  std::ofstream(path) << document.dump();
  test::expectInputError([&] { loadGpModel(path); }, {path, 0, field, words});
  std::filesystem::remove(path);
}

TEST(GpModelFile, KeepsAGreyBoxPriorAndRefusesAnUnknownOne) {
  const std::string path = temporaryPath("kart_gp_prior.json");
  GpModelFile grey = model();
  grey.prior = GpPrior::kNominal;
  saveGpModel(path, grey);
  EXPECT_EQ(loadGpModel(path).prior, GpPrior::kNominal);
  std::filesystem::remove(path);
  expectBroken([](nlohmann::json& d) { d["prior"] = "physics"; }, "prior", "zero");
  // Files from before the prior were black boxes.
  nlohmann::json old = gpModelJson(model());
  old.erase("prior");
  std::ofstream(path) << old.dump();
  EXPECT_EQ(loadGpModel(path).prior, GpPrior::kZero);
  std::filesystem::remove(path);
}

TEST(GpModelFile, EachMalformedFileSaysWhichFieldIsWrong) {
  expectBroken([](nlohmann::json& d) { d["format"] = "kart-gp/2"; }, "format", "kart-gp/1");
  expectBroken([](nlohmann::json& d) { d["inputs"][3] = "acc"; }, "inputs[3]", "acc_cmd");
  expectBroken([](nlohmann::json& d) { d["outputs"].erase("dyaw_rate"); }, "outputs.dyaw_rate",
               "missing");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["lengthscales"][2] = -1.0; },
               "outputs.dvy.lengthscales[2]", "positive");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["lengthscales"].erase(5); },
               "outputs.dvy.lengthscales", "6 entries");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["noise_std"] = 0.0; },
               "outputs.dvy.noise_std", "positive");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["signal_std"] = "big"; },
               "outputs.dvy.signal_std", "number");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dyaw_rate"]["sod_inputs"][4].erase(0); },
               "outputs.dyaw_rate.sod_inputs[4]", "6 entries");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["sod_targets"].erase(0); },
               "outputs.dvy.sod_targets", "25 entries");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["alpha"][0] = 1e3; },
               "outputs.dvy.alpha", "does not match");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["t_nn"] = 0; }, "outputs.dvy.t_nn",
               ">= 1");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["kernel"] = "matern"; },
               "outputs.dvy.kernel", "se-ard");
}

TEST(GpModelFile, AModelOutsideItsBoundsOrNotFiniteWhereItHasDataIsRefused) {
  // Numbers that parse but make the kernel's arithmetic overflow: 1/l^2 and s^2 are infinite.
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["lengthscales"][1] = 1e-300; },
               "outputs.dvy.lengthscales", "within [1e-06, 1e+06]");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dyaw_rate"]["signal_std"] = 1e200; },
               "outputs.dyaw_rate.signal_std", "within");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["sod_targets"][3] = 1e200; },
               "outputs.dvy.sod_targets", "within");
  expectBroken([](nlohmann::json& d) { d["outputs"]["dvy"]["output_mean"] = -1e9; },
               "outputs.dvy.output_mean", "within");
  // Two equal SoD inputs and almost no noise: K + noise is singular to the working precision.
  expectBroken(
      [](nlohmann::json& d) {
        nlohmann::json& o = d["outputs"]["dvy"];
        o["sod_inputs"][1] = o["sod_inputs"][0];
        o["noise_std"] = 1e-6;
        o["signal_std"] = 1e6;
      },
      "outputs.dvy.alpha", "");
}

TEST(GpModelFile, NotJsonOrMissingFileIsAClearError) {
  const std::string path = temporaryPath("kart_gp_text.json");
  std::ofstream(path) << "{\"format\": ";
  test::expectInputError([&] { loadGpModel(path); }, {path, 1, "", "not valid JSON"});
  // Found by gp_model_fuzz: a number beyond a double's range was nlohmann's out_of_range,
  // not its parse_error, and ended `kart` with exit 1.
  std::ofstream(path) << "{\"format\": 0.315106E6525765383}";
  test::expectInputError([&] { loadGpModel(path); }, {path, 0, "", "number overflow"});
  std::filesystem::remove(path);
  test::expectInputError([&] { loadGpModel(temporaryPath("kart_gp_none.json")); },
                         {temporaryPath("kart_gp_none.json"), 0, "", "cannot open"});
}

TEST(GpAccelerationModels, JacobiansMatchFiniteDifferencesAndNnWithAllPointsIsSod) {
  const GpModelFile m = model(25);
  const SodGpModel sod(m);
  const NearestNeighbourGpModel nn(m);
  AccelerationInput x;
  x << 0.2, -0.3, 0.4, 0.1, -0.2, 0.3;
  AccelerationJacobian j_sod, j_nn;
  const AccelerationOutput y_sod = sod.evaluate(x, &j_sod);
  const AccelerationOutput y_nn = nn.evaluate(x, &j_nn);
  EXPECT_TRUE(test::compareMatrices(y_nn, y_sod, 1e-9));
  EXPECT_TRUE(test::compareMatrices(j_nn, j_sod, 1e-9));
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return sod.evaluate(AccelerationInput(z));
      },
      Eigen::VectorXd(x));
  EXPECT_TRUE(test::compareMatrices(j_sod, numeric, test::kFiniteDifferenceTolerance));
  EXPECT_TRUE(test::compareMatrices(nn.standardDeviation(x), sod.standardDeviation(x), 1e-9));
  // The stored mean is the numpy formula m + k(x, X) alpha.
  double by_hand = m.dvy.output_mean;
  for (Eigen::Index i = 0; i < m.dvy.sod_inputs.rows(); ++i) {
    by_hand += m.dvy.alpha(i) * seArdKernel(x, m.dvy.sod_inputs.row(i).transpose(), m.dvy.hyper);
  }
  EXPECT_NEAR(y_sod(0), by_hand, 1e-9);
}

TEST(PriorPlusGpModel, AddsThePriorAndTheGpAndTheirJacobians) {
  const GpModelFile m = model(25);
  const SodGpModel residual(m);
  const NominalModel nominal{KartParams{}};
  const PriorPlusGpModel grey(gpPriorModel(GpPrior::kNominal, nominal), residual);
  AccelerationInput x;
  x << 6.0, 0.1, 0.3, 0.5, 0.05, -0.2;
  AccelerationJacobian j_grey, j_prior, j_residual;
  const AccelerationOutput y = grey.evaluate(x, &j_grey);
  EXPECT_TRUE(test::compareMatrices(
      y, nominal.evaluate(x, &j_prior) + residual.evaluate(x, &j_residual), 1e-14));
  EXPECT_TRUE(test::compareMatrices(j_grey, j_prior + j_residual, 1e-14));
  EXPECT_TRUE(test::compareMatrices(grey.evaluate(x), y, 1e-14));
  const Eigen::MatrixXd numeric = centralDifferenceJacobian(
      [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
        return grey.evaluate(AccelerationInput(z));
      },
      Eigen::VectorXd(x));
  EXPECT_TRUE(test::compareMatrices(j_grey, numeric, test::kFiniteDifferenceTolerance));
  EXPECT_EQ(grey.name(), "nominal+gp-sod");
}

}  // namespace
}  // namespace kart
