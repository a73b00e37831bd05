// The LbNMPC's GP inside the OCP: a GP trained on noise-free samples of the nominal model
// gives the nominal OCP's solution, the neighbour sets follow the shifted prediction, and
// the settings and guesses that make no GP controller are refused.

#include "controller/gp_interval_models.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controller/ipopt_solver.h"
#include "controller/nmpc.h"
#include "models/nominal_model.h"
#include "tests/controller/controller_fixtures.h"
#include "tests/test_util/input_error_assertions.h"
#include "tests/test_util/numeric_assertions.h"
#include "tests/tracks/track_fixtures.h"

namespace kart {
namespace {

/// A stadium, its centre line and the nominal model: the truth of these tests.
struct World {
  World()
      : track("stadium", test::stadiumPoints(120.0, 12.0, 0.5)),
        reference(ReferenceLine::centreLine(track)),
        nominal(params),
        dynamics(nominal, track),
        ocp(OcpSettings{}, dynamics, reference, params) {}
  KartParams params;
  Track track;
  ReferenceLine reference;
  NominalModel nominal;
  SpatialDynamics dynamics;
  Ocp ocp;  ///< the nominal OCP
};

/// Noise-free samples of the nominal model around the nodes of `trajectories`: each node's
/// x_gp and `per_node` Gaussian perturbations of it.
GpModelFile modelTrainedOnNominal(const AccelerationModel& nominal,
                                  const std::vector<OcpTrajectory>& trajectories, int per_node) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  AccelerationInput spread;
  spread << 0.4, 0.08, 0.08, 0.3, 0.02, 0.1;
  std::vector<AccelerationInput> sites;
  for (const OcpTrajectory& trajectory : trajectories) {
    for (const StateVector& x : trajectory.x) {
      const AccelerationInput centre = accelerationInputOf(x);
      sites.push_back(centre);
      for (int k = 0; k < per_node; ++k) {
        AccelerationInput site = centre;
        for (int i = 0; i < 6; ++i) site(i) += spread(i) * normal(random);
        sites.push_back(site);
      }
    }
  }
  Eigen::MatrixXd inputs(static_cast<Eigen::Index>(sites.size()), 6);
  Eigen::VectorXd dvy(inputs.rows()), dyaw_rate(inputs.rows());
  for (Eigen::Index i = 0; i < inputs.rows(); ++i) {
    inputs.row(i) = sites[static_cast<std::size_t>(i)].transpose();
    const AccelerationOutput y = nominal.evaluate(sites[static_cast<std::size_t>(i)]);
    dvy(i) = y(0);
    dyaw_rate(i) = y(1);
  }
  GpTrainingSettings training;
  training.min_noise_std = 1e-3;  // noise-free targets
  training.max_points = 300;
  training.max_iterations = 100;
  GpModelFile model;
  model.dvy = fitGpOutputModel(inputs, dvy, training, 1.0, 30);
  model.dyaw_rate = fitGpOutputModel(inputs, dyaw_rate, training, 1.0, 50);
  return model;
}

/// Largest |a - b| of one state component over the nodes.
double largestDifference(const OcpTrajectory& a, const OcpTrajectory& b, int component) {
  double worst = 0.0;
  for (std::size_t j = 0; j < a.x.size(); ++j) {
    worst = std::max(worst, std::abs(a.x[j](component) - b.x[j](component)));
  }
  return worst;
}

/// The GP's largest error against the nominal model at the nodes of `trajectory`, with
/// interval j's model at node j [dvy m/s^2, d yaw_rate rad/s^2].
AccelerationOutput modelErrorAlong(const IntervalModels& models, const AccelerationModel& nominal,
                                   const OcpTrajectory& trajectory) {
  AccelerationOutput worst = AccelerationOutput::Zero();
  for (std::size_t j = 0; j + 1 < trajectory.x.size(); ++j) {
    const AccelerationInput x = accelerationInputOf(trajectory.x[j]);
    const AccelerationOutput error =
        models.intervalModel(static_cast<int>(j)).evaluate(x) - nominal.evaluate(x);
    worst = worst.cwiseMax(error.cwiseAbs());
  }
  return worst;
}

TEST(GpIntervalModels, TrainedOnTheNominalModelTheyGiveTheNominalSolution) {
  World w;
  IpoptOcpSolver solver(test::untimedIpopt());
  const double s0 = 110.0;  // a 12 m half circle ahead
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 9.0;
  x0(kEy) = -0.5;
  const SolveResult nominal = solver.solve(w.ocp, s0, x0, nullptr);
  ASSERT_EQ(nominal.status, SolveStatus::kSolved);
  const GpModelFile model =
      modelTrainedOnNominal(w.nominal, {nominal.solution.primal, w.ocp.coldStart(x0)}, 20);

  for (const std::string mode : {"nn", "sod"}) {
    SCOPED_TRACE(mode);
    GpControllerSettings settings;
    settings.mode = mode;
    GpIntervalModels models(model, settings, w.ocp.intervals());
    const SodGpModel whole(model);
    const SpatialDynamics gp_dynamics(whole, w.track);
    Ocp gp_ocp(OcpSettings{}, gp_dynamics, w.reference, w.params, &models);
    // As in a warm-started NMPC step: the sets chosen along the last plan, the solver
    // started from it. (The SoD GP, valid everywhere the data is, also from a cold start;
    // a local GP is only valid near its node's site, so a cold start's first iterates far
    // from it would find optima in the local GPs' extrapolation: the NMPC never does that.)
    models.prepare(nominal.solution.primal);
    const SolveResult gp = solver.solve(gp_ocp, s0, x0, mode == "nn" ? &nominal.solution : nullptr);
    ASSERT_EQ(gp.status, SolveStatus::kSolved);

    // The tolerance follows from the model error. Along the plan the GP is within
    // e = (0.02 m/s^2, 0.05 rad/s^2) of the nominal model (checked first; measured 0.007 /
    // 0.013 for nn, 0.002 / 0.004 for sod). An acceleration error e held over the horizon's
    // T < 4 s moves a velocity by at most e T and the offset by e T^2 / 2. Speed and time
    // are decisions, not model outputs: the optimum moves them by the small change in the
    // predicted path (measured 0.055 m/s, 6 ms for nn); 0.1 m/s and 20 ms are 2-3x that. The
    // cost (flat at the optimum, measured 3e-4 relative) within 0.5 %, the first command
    // (what a kart would get) within 5 mrad and 0.02 m/s^2 (measured 1e-4, 3e-4).
    const AccelerationOutput e(0.02, 0.05);
    const AccelerationOutput error = modelErrorAlong(models, w.nominal, gp.solution.primal);
    EXPECT_LT(error(0), e(0));
    EXPECT_LT(error(1), e(1));
    const double horizon_s = nominal.solution.primal.x.back()(kTime);
    ASSERT_LT(horizon_s, 4.0);
    const OcpTrajectory& a = gp.solution.primal;
    const OcpTrajectory& b = nominal.solution.primal;
    EXPECT_LT(largestDifference(a, b, kVy), e(0) * 4.0);
    EXPECT_LT(largestDifference(a, b, kYawRate), e(1) * 4.0);
    EXPECT_LT(largestDifference(a, b, kEy), e(0) * 4.0 * 4.0 / 2.0);
    EXPECT_LT(largestDifference(a, b, kVx), 0.1);
    EXPECT_LT(largestDifference(a, b, kTime), 0.02);
    EXPECT_NEAR(gp.cost, nominal.cost, 5e-3 * nominal.cost);
    EXPECT_NEAR(a.x[1](kSteer), b.x[1](kSteer), 5e-3);
    EXPECT_NEAR(a.x[1](kAcc), b.x[1](kAcc), 0.02);
  }
}

/// The T_NN rows of `inputs` nearest to `site` in the lengthscale metric, sorted.
std::vector<Eigen::Index> bruteForceNeighbours(const GpOutputModel& output,
                                               const AccelerationInput& site) {
  std::vector<std::pair<double, Eigen::Index>> distances;
  for (Eigen::Index i = 0; i < output.sod_inputs.rows(); ++i) {
    const Eigen::VectorXd d =
        (output.sod_inputs.row(i).transpose() - site).cwiseQuotient(output.hyper.lengthscales);
    distances.emplace_back(d.squaredNorm(), i);
  }
  std::sort(distances.begin(), distances.end());
  std::vector<Eigen::Index> out;
  for (int k = 0; k < output.t_nn; ++k)
    out.push_back(distances[static_cast<std::size_t>(k)].second);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(GpIntervalModels, NeighbourSetsFollowTheShiftedPrediction) {
  World w;
  IpoptOcpSolver ipopt(test::untimedIpopt());
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 9.0;
  const SolveResult nominal = ipopt.solve(w.ocp, 5.0, x0, nullptr);
  ASSERT_EQ(nominal.status, SolveStatus::kSolved);
  const GpModelFile model =
      modelTrainedOnNominal(w.nominal, {nominal.solution.primal, w.ocp.coldStart(x0)}, 4);
  GpIntervalModels models(model, GpControllerSettings{}, w.ocp.intervals());
  const SodGpModel whole(model);
  const SpatialDynamics gp_dynamics(whole, w.track);
  Ocp gp_ocp(OcpSettings{}, gp_dynamics, w.reference, w.params, &models);
  NmpcController nmpc(NmpcSettings{}, gp_ocp, ipopt, w.params);

  // The first call: the sets are chosen at the cold start, every node at the measurement.
  Observation first;
  first.x = 5.0;
  first.y = -12.0;
  first.vx = 9.0;
  const NmpcStep step = nmpc.step(first);
  ASSERT_EQ(step.source, CommandSource::kSolver);
  const OcpTrajectory plan = *step.plan;
  const AccelerationInput at_x0 = accelerationInputOf(gp_ocp.coldStart(x0).x[0]);
  for (int j = 0; j < gp_ocp.intervals(); ++j) {
    EXPECT_EQ(models.sites()[j], at_x0);
    EXPECT_EQ(models.neighbours(j, 0), bruteForceNeighbours(model.dvy, at_x0));
  }

  // The second, 0.5 m on along the straight: the sets are chosen along the plan shifted.
  Observation second = first;
  second.time = 0.05;
  second.x = 5.5;
  second.vx = plan.x[1](kVx);
  ASSERT_EQ(nmpc.step(second).source, CommandSource::kSolver);
  OcpSolution previous;
  previous.primal = plan;
  const OcpTrajectory shifted = shiftedSolution(gp_ocp, previous, 0.5).primal;
  int distinct = 0;
  for (int j = 0; j < gp_ocp.intervals(); ++j) {
    SCOPED_TRACE(j);
    const AccelerationInput site = accelerationInputOf(shifted.x[j]);
    EXPECT_LT((models.sites()[j] - site).norm(), 1e-12);
    EXPECT_EQ(models.neighbours(j, 0), bruteForceNeighbours(model.dvy, site));
    EXPECT_EQ(models.neighbours(j, 1), bruteForceNeighbours(model.dyaw_rate, site));
    if (j > 0 && models.neighbours(j, 0) != models.neighbours(0, 0)) ++distinct;
  }
  // The plan accelerates, so the nodes' sets are not all the first node's.
  EXPECT_GT(distinct, 0);
}

TEST(GpIntervalModels, RefusesBadSettingsAndShortGuesses) {
  World w;
  const OcpTrajectory cold = w.ocp.coldStart(StateVector::Zero());
  const GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 1);
  GpControllerSettings settings;
  settings.mode = "full";
  test::expectInputError([&] { GpIntervalModels(model, settings, 33); },
                         {"GP controller settings", 0, "mode", "nn or sod"});
  settings = {};
  settings.t_nn_dyaw_rate = -1;
  test::expectInputError([&] { GpIntervalModels(model, settings, 33); },
                         {"GP controller settings", 0, "t_nn_dyaw_rate", ">= 0"});
  GpIntervalModels models(model, GpControllerSettings{}, 33);
  OcpTrajectory short_guess = cold;
  short_guess.x.resize(10);
  EXPECT_THROW(models.prepare(short_guess), std::invalid_argument);
  // Evaluated before any selection: a programming error, said so.
  EXPECT_THROW(models.intervalModel(0).evaluate(AccelerationInput::Zero()), std::logic_error);
}

TEST(GpIntervalModels, AGreyBoxFileAddsItsGpsToThePriorAndNeedsIt) {
  World w;
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 6.0;
  const OcpTrajectory cold = w.ocp.coldStart(x0);
  GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 1);
  model.prior = "nominal";
  EXPECT_THROW(GpIntervalModels(model, GpControllerSettings{}, 33), std::invalid_argument);
  GpIntervalModels grey(model, GpControllerSettings{}, 33, &w.nominal);
  model.prior = "zero";
  GpIntervalModels black(model, GpControllerSettings{}, 33, &w.nominal);  // prior ignored
  grey.prepare(cold);
  black.prepare(cold);
  AccelerationInput x;  // a moving kart (the nominal model needs vx > 0)
  x << 6.0, 0.1, 0.3, 0.5, 0.05, -0.2;
  AccelerationJacobian j_grey, j_black, j_nominal;
  const AccelerationOutput y_grey = grey.intervalModel(3).evaluate(x, &j_grey);
  const AccelerationOutput y_black = black.intervalModel(3).evaluate(x, &j_black);
  const AccelerationOutput y_nominal = w.nominal.evaluate(x, &j_nominal);
  EXPECT_TRUE(test::compareMatrices(y_grey, y_black + y_nominal, 1e-12));
  EXPECT_TRUE(test::compareMatrices(j_grey, j_black + j_nominal, 1e-12));
  GpControllerSettings sod;
  sod.mode = "sod";
  model.prior = "nominal";
  GpIntervalModels grey_sod(model, sod, 33, &w.nominal);
  EXPECT_EQ(grey_sod.intervalModel(0).name(), "nominal+gp-sod");
}

}  // namespace
}  // namespace kart
