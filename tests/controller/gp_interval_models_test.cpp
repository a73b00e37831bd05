// The LbNMPC's GP inside the OCP: a GP trained on noise-free samples of the nominal model
// gives the nominal OCP's solution, the neighbour sets follow the shifted prediction, and
// the settings and guesses that make no GP controller are refused.

#include "controller/gp_interval_models.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/finite_difference.h"
#include "controller/ipopt_solver.h"
#include "controller/nmpc.h"
#include "controller/rti_solver.h"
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
/// x_gp and `per_node` Gaussian perturbations of it; sigma_n at least `min_noise_std` (the
/// default: as good as noise-free).
GpModelFile modelTrainedOnNominal(const AccelerationModel& nominal,
                                  const std::vector<OcpTrajectory>& trajectories, int per_node,
                                  double min_noise_std = 1e-3) {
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
  training.min_noise_std = min_noise_std;
  // The data are a narrow cloud around the trajectories and the function smooth: its
  // lengthscales are many times the cloud's spread (the default caps them at 3 of it).
  training.max_lengthscale = 100.0;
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
AccelerationOutput modelErrorAlong(const Ocp& ocp, const OcpData& data,
                                   const AccelerationModel& nominal,
                                   const OcpTrajectory& trajectory) {
  AccelerationOutput worst = AccelerationOutput::Zero();
  for (std::size_t j = 0; j + 1 < trajectory.x.size(); ++j) {
    const AccelerationInput x = accelerationInputOf(trajectory.x[j]);
    const AccelerationOutput error =
        ocp.intervalModel(data, static_cast<int>(j)).evaluate(x) - nominal.evaluate(x);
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

  for (const GpMode mode : {GpMode::kNearestNeighbour, GpMode::kSubsetOfData}) {
    SCOPED_TRACE(std::string(enumName(mode)));
    GpControllerSettings settings;
    settings.mode = mode;
    const GpIntervalModels models(model, settings);
    const SodGpModel whole(model);
    const SpatialDynamics gp_dynamics(whole, w.track);
    const Ocp gp_ocp(OcpSettings{}, gp_dynamics, w.reference, w.params,
                     OcpOptions{.interval_models = &models});
    OcpData data = gp_ocp.createData();
    // As in a warm-started NMPC step: the sets chosen along the last plan, the solver
    // started from it. (The SoD GP, valid everywhere the data is, also from a cold start;
    // a local GP is only valid near its node's site, so a cold start's first iterates far
    // from it would find optima in the local GPs' extrapolation: the NMPC never does that.)
    gp_ocp.prepare(data, nominal.solution.primal);
    const SolveResult gp = solver.solve(
        gp_ocp, data, s0, x0, mode == GpMode::kNearestNeighbour ? &nominal.solution : nullptr);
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
    const AccelerationOutput error = modelErrorAlong(gp_ocp, data, w.nominal, gp.solution.primal);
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
  const GpIntervalModels models(model, GpControllerSettings{});
  const SodGpModel whole(model);
  const SpatialDynamics gp_dynamics(whole, w.track);
  const Ocp gp_ocp(OcpSettings{}, gp_dynamics, w.reference, w.params,
                   OcpOptions{.interval_models = &models});
  NmpcController nmpc(NmpcSettings{}, gp_ocp, ipopt, w.params);
  const GpIntervalModelsData& nodes = GpIntervalModelsData::of(nmpc.data());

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
    EXPECT_EQ(nodes.sites()[j], at_x0);
    EXPECT_EQ(nodes.neighbours(j, 0), bruteForceNeighbours(model.dvy, at_x0));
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
    EXPECT_LT((nodes.sites()[j] - site).norm(), 1e-12);
    EXPECT_EQ(nodes.neighbours(j, 0), bruteForceNeighbours(model.dvy, site));
    EXPECT_EQ(nodes.neighbours(j, 1), bruteForceNeighbours(model.dyaw_rate, site));
    if (j > 0 && nodes.neighbours(j, 0) != nodes.neighbours(0, 0)) ++distinct;
  }
  // The plan accelerates, so the nodes' sets are not all the first node's.
  EXPECT_GT(distinct, 0);
}

TEST(GpIntervalModels, TheUncertaintyPenaltyAndItsDerivativesMatchFiniteDifferences) {
  // Data around a straight at 6 m/s; a trajectory that leaves them along the horizon
  // (faster, more lock), so that the hinge is off at the first nodes and on at the last.
  // The noise as in the kart's models (a near noise-free GP's variance is s^2 minus almost
  // s^2, too ill-conditioned for finite differences).
  World w;
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 6.0;
  const OcpTrajectory cold = w.ocp.coldStart(x0);
  GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 3, 0.1);
  OcpTrajectory leaving = cold;
  const int n = w.ocp.intervals();
  for (int j = 0; j <= n; ++j) {
    const double away = std::max(0.0, (j - 12.0) / (n - 12.0));
    leaving.x[j](kVx) += 2.0 * away;
    leaving.x[j](kSteer) += 0.08 * away;
    leaving.x[j](kVy) = -0.05 * away;
    leaving.x[j](kYawRate) = 0.3 * away;
    if (j < n) leaving.u[j](kDSteer) = 0.01 * j;
  }
  for (const GpPrior prior : {GpPrior::kZero, GpPrior::kNominal}) {
    for (const GpMode mode : {GpMode::kNearestNeighbour, GpMode::kSubsetOfData}) {
      SCOPED_TRACE(std::string(enumName(prior)) + ", " + std::string(enumName(mode)));
      model.prior = prior;
      GpControllerSettings settings;
      settings.mode = mode;
      const GpIntervalModels models(model, settings, &w.nominal);
      const UncertaintyPenalty penalty = gpUncertaintyPenalty(model, settings);
      const Ocp plain(OcpSettings{}, w.dynamics, w.reference, w.params,
                      OcpOptions{.interval_models = &models});
      const Ocp ocp(OcpSettings{}, w.dynamics, w.reference, w.params,
                    OcpOptions{.interval_models = &models, .penalty = penalty});
      const UncertaintyTerm* term = ocp.costTerm<UncertaintyTerm>();
      ASSERT_NE(term, nullptr);
      ASSERT_EQ(plain.costTerm<UncertaintyTerm>(), nullptr);
      OcpData data = ocp.createData(), plain_data = plain.createData();
      ocp.prepare(data, leaving);
      plain.prepare(plain_data, leaving);
      const CostContext context{ocp, data, 3.0};
      EXPECT_FALSE(ocp.costTermAt(*term, 0));  // node 0 is the measurement
      EXPECT_FALSE(ocp.costTermAt(*term, n));

      // The cost is the plain one plus 1/2 |r_j|^2; the hinge is off near the data.
      double penalty_cost = 0.0;
      int active = 0;
      for (int j = 1; j < n; ++j) {
        const Eigen::Vector2d r = term->residual(context, j, leaving.x[j], nullptr);
        penalty_cost += 0.5 * r.squaredNorm();
        active += r.squaredNorm() > 0.0 ? 1 : 0;
        if (j <= 5) {
          EXPECT_EQ(r.squaredNorm(), 0.0) << j;
        }
      }
      EXPECT_GT(active, 5);
      EXPECT_NEAR(ocp.cost(data, 3.0, leaving) - plain.cost(plain_data, 3.0, leaving), penalty_cost,
                  1e-12 * penalty_cost);

      // The residual's Jacobian against finite differences; the cost's gradient is the plain
      // one plus J' r, its Gauss-Newton curvature J' J.
      std::vector<StateVector> gx(n + 1), gx_plain(n + 1);
      std::vector<InputVector> gu(n), gu_plain(n);
      ocp.costGradient(data, 3.0, leaving, gx, gu);
      plain.costGradient(plain_data, 3.0, leaving, gx_plain, gu_plain);
      for (int j = 1; j < n; ++j) {
        SCOPED_TRACE(j);
        UncertaintyTerm::Jacobian jacobian;
        const Eigen::Vector2d r = term->residual(context, j, leaving.x[j], &jacobian);
        const Eigen::MatrixXd numeric = centralDifferenceJacobian(
            [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
              return term->residual(context, j, StateVector(x), nullptr);
            },
            leaving.x[j]);
        EXPECT_TRUE(test::compareMatrices(jacobian, numeric, test::kFiniteDifferenceTolerance));
        EXPECT_TRUE(test::compareMatrices(gx[j] - gx_plain[j], jacobian.transpose() * r, 1e-12));
        StateHessian curvature = StateHessian::Zero();
        term->evaluate(context, j, leaving.x[j], &leaving.u[j], {nullptr, nullptr, &curvature});
        EXPECT_TRUE(test::compareMatrices(curvature, jacobian.transpose() * jacobian, 1e-12));
      }
    }
  }
}

TEST(GpIntervalModels, TheCautiousPlanStaysNearerTheData) {
  // The same data and start, the OCP solved to convergence by the SQP with and without
  // the penalty: without it the plan speeds up to where the GP has no data (its std far
  // above the bound); with it, much less far. (A converged SQP is at a KKT point of the
  // NLP. Ipopt, the independent check of the nominal OCP, does not converge on the
  // penalised one within 300 iterations: the std's curvature, which Gauss-Newton leaves
  // out, is large where the GP leaves its data; started at the SQP's solution it stays
  // there, no lower in cost.)
  World w;
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 6.0;
  const OcpTrajectory cold = w.ocp.coldStart(x0);
  const GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 3, 0.1);
  const int n = w.ocp.intervals();
  const AccelerationOutput bound = gpCoverageBound(model);
  RtiSolverSettings converging;
  converging.cold_iterations = converging.interval_model_iterations = 100;
  converging.step_tolerance = 1e-9;
  converging.rescue = false;
  IpoptSolverSettings patient = test::untimedIpopt();
  patient.max_iterations = 300;
  double worst[2] = {0.0, 0.0}, top_speed[2] = {0.0, 0.0};
  for (const bool cautious : {false, true}) {
    SCOPED_TRACE(cautious ? "cautious" : "plain");
    const GpIntervalModels models(model, GpControllerSettings{});
    const Ocp ocp(
        OcpSettings{}, w.dynamics, w.reference, w.params,
        OcpOptions{.interval_models = &models,
                   .penalty = cautious ? gpUncertaintyPenalty(model, GpControllerSettings{})
                                       : UncertaintyPenalty{}});
    OcpData data = ocp.createData();
    ocp.prepare(data, cold);
    OcpSolution warm;
    warm.primal = cold;
    RtiOcpSolver rti(converging);
    const SolveResult result = rti.solve(ocp, data, 3.0, x0, &warm);
    ASSERT_EQ(result.status, SolveStatus::kSolved);
    EXPECT_LT(result.iterations, 100) << "the SQP should converge, not hit its cap";
    for (int j = 1; j < n; ++j) {
      const StateVector& x = result.solution.primal.x[j];
      const AccelerationOutput deviation =
          ocp.intervalModel(data, j).standardDeviation(accelerationInputOf(x));
      worst[cautious] = std::max(worst[cautious], (deviation - bound).maxCoeff());
      top_speed[cautious] = std::max(top_speed[cautious], x(kVx));
    }
    IpoptOcpSolver ipopt(patient);
    const SolveResult from_sqp = ipopt.solve(ocp, data, 3.0, x0, &result.solution);
    EXPECT_GE(from_sqp.cost, result.cost - 1e-6 * result.cost);
  }
  EXPECT_GT(worst[0], 0.0);  // without the penalty the plan leaves the data
  EXPECT_LT(worst[1], 0.5 * worst[0]);
  EXPECT_LT(top_speed[1], top_speed[0] - 1.0);  // by holding back the speed
}

TEST(GpIntervalModels, RefusesBadSettingsAndShortGuesses) {
  World w;
  const OcpTrajectory cold = w.ocp.coldStart(StateVector::Zero());
  const GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 1);
  GpControllerSettings settings;
  settings.t_nn_dyaw_rate = -1;
  test::expectInputError(
      [&] { GpIntervalModels(model, settings); },
      {"GP controller settings", 0, "t_nn_dyaw_rate", "must be in [0, 1000], not -1"});
  const GpIntervalModels models(model, GpControllerSettings{});
  const std::unique_ptr<GpIntervalModelsData> nodes = models.createNodes(33);
  OcpTrajectory short_guess = cold;
  short_guess.x.resize(10);
  EXPECT_THROW(models.prepare(short_guess, *nodes), std::invalid_argument);
  // Evaluated before any selection: a programming error, said so.
  EXPECT_THROW(models.intervalModel(*nodes, 0).evaluate(AccelerationInput::Zero()),
               std::logic_error);
  EXPECT_THROW(static_cast<void>(models.createNodes(0)), std::invalid_argument);
  // The data of an OCP without GPs are not a GP's.
  EXPECT_THROW(static_cast<void>(GpIntervalModelsData::of(w.ocp.createData())),
               std::invalid_argument);
}

TEST(GpIntervalModels, AGreyBoxFileAddsItsGpsToThePriorAndNeedsIt) {
  World w;
  StateVector x0 = StateVector::Zero();
  x0(kVx) = 6.0;
  const OcpTrajectory cold = w.ocp.coldStart(x0);
  GpModelFile model = modelTrainedOnNominal(w.nominal, {cold}, 1);
  model.prior = GpPrior::kNominal;
  EXPECT_THROW(GpIntervalModels(model, GpControllerSettings{}), std::invalid_argument);
  const GpIntervalModels grey(model, GpControllerSettings{}, &w.nominal);
  model.prior = GpPrior::kZero;
  const GpIntervalModels black(model, GpControllerSettings{}, &w.nominal);  // prior ignored
  const std::unique_ptr<GpIntervalModelsData> grey_nodes = grey.createNodes(33);
  const std::unique_ptr<GpIntervalModelsData> black_nodes = black.createNodes(33);
  grey.prepare(cold, *grey_nodes);
  black.prepare(cold, *black_nodes);
  AccelerationInput x;  // a moving kart (the nominal model needs vx > 0)
  x << 6.0, 0.1, 0.3, 0.5, 0.05, -0.2;
  AccelerationJacobian j_grey, j_black, j_nominal;
  const AccelerationOutput y_grey = grey.intervalModel(*grey_nodes, 3).evaluate(x, &j_grey);
  const AccelerationOutput y_black = black.intervalModel(*black_nodes, 3).evaluate(x, &j_black);
  const AccelerationOutput y_nominal = w.nominal.evaluate(x, &j_nominal);
  EXPECT_TRUE(test::compareMatrices(y_grey, y_black + y_nominal, 1e-12));
  EXPECT_TRUE(test::compareMatrices(j_grey, j_black + j_nominal, 1e-12));
  GpControllerSettings sod;
  sod.mode = GpMode::kSubsetOfData;
  model.prior = GpPrior::kNominal;
  const GpIntervalModels grey_sod(model, sod, &w.nominal);
  EXPECT_EQ(grey_sod.intervalModel(*grey_sod.createNodes(33), 0).name(), "nominal+gp-sod");
}

}  // namespace
}  // namespace kart
