#include "experiments/collect.h"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"

namespace kart::experiments {
namespace {

double rmse(const std::vector<DataSample>& samples, double DataSample::*estimate,
            double DataSample::*truth) {
  double sum = 0.0;
  for (const DataSample& d : samples) sum += std::pow(d.*estimate - d.*truth, 2);
  return samples.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(samples.size()));
}

}  // namespace

CollectConfig::CollectConfig() {
  // As on the real kart: noisy sensors.
  race.sim.sensors.pose.noise_std = 0.02;
  race.sim.sensors.pose.angle_noise_std = 0.005;
  race.sim.sensors.velocity.noise_std = 0.02;
  race.sim.sensors.velocity.angle_noise_std = 0.005;
  race.sim.sensors.imu.noise_std = 0.1;
  // A collecting driver rides out more failed solves on its last plan than a racing one:
  // a ten-lap run with randomised settings safe-stopped (and slid off) after five.
  race.nmpc.max_consecutive_failures = 10;
}

void validateCollectConfig(const CollectConfig& config, const std::string& source) {
  checkRanges(config, source);
  if (config.randomisation.grip_scale_min > config.randomisation.grip_scale_max) {
    throw InputError(source, 0, "randomisation.grip_scale_min", "must not be above grip_scale_max");
  }
  withKeyPrefix("race", [&] { validateRaceConfig(config.race, source); });
}

CollectOutcome collectData(const Track& track, const KartParams& params,
                           const CollectConfig& config, int laps, int seed,
                           const std::string& out_dir) {
  if (!(config.perturbation.correlation_s > 0.0)) {
    throw InputError("collect config", 0, "perturbation.correlation_s", "must be positive");
  }
  std::mt19937_64 random(static_cast<std::uint64_t>(seed) * 7919u + 17u);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double period = config.race.nmpc.control_period_s;
  const PerturbationConfig& p = config.perturbation;
  const double keep = std::exp(-period / p.correlation_s);
  const double drive = std::sqrt(1.0 - keep * keep);

  CollectOutcome outcome;
  std::vector<DataSample> noise_free;
  double wall_time_s = 0.0;
  int laps_left = laps;
  int laps_before = 0;  // laps driven (completed or lost) before this run
  for (int run = 0; laps_left > 0; ++run) {
    RaceConfig race = config.race;
    race.sim.sensors.seed = seed + 7919 * run;  // each run its own noise
    Command perturbation;                       // from standstill: none yet
    std::vector<DataSample> samples;
    SampledSignals measured, true_signals;
    Command in_force;  // the command sent at the previous step: the actuators' target now
    int lap = 1;
    RaceHooks hooks;
    hooks.before_lap = [&](int next, RaceConfig& lap_config) {
      const LapRandomisation& r = config.randomisation;
      lap = next;
      lap_config.model_grip_scale =
          r.grip_scale_min + 0.5 * (unit(random) + 1.0) * (r.grip_scale_max - r.grip_scale_min);
      lap_config.line_offset_m = r.line_offset_max_m * unit(random);
      lap_config.ocp.weights.terminal_offset =
          race.ocp.weights.terminal_offset * std::pow(10.0, r.weight_decades * unit(random));
      lap_config.ocp.weights.terminal_time =
          race.ocp.weights.terminal_time * std::pow(10.0, r.weight_decades * unit(random));
    };
    hooks.perturb = [&](double, Command& command) {
      perturbation.acc = keep * perturbation.acc + drive * p.acc_std * normal(random);
      perturbation.steer = keep * perturbation.steer + drive * p.steer_std * normal(random);
      perturbation.tv = keep * perturbation.tv + drive * p.tv_std * normal(random);
      command.acc += perturbation.acc;
      command.steer += perturbation.steer;
      command.tv += perturbation.tv;
    };
    hooks.after_step = [&](const RaceLogRow& row, const sim::PlantState& truth) {
      DataSample d;
      d.time = row.time;
      d.lap = laps_before + lap;
      d.x = row.measured.x, d.y = row.measured.y, d.yaw = row.measured.yaw;
      d.s = row.frenet.s, d.e_y = row.frenet.e_y, d.e_psi = row.frenet.e_psi;
      d.vx = row.measured.vx;
      d.acc_cmd = in_force.acc, d.steer = in_force.steer, d.tv = in_force.tv;
      d.true_vx = truth.vx, d.true_vy = truth.vy, d.true_yaw_rate = truth.yaw_rate;
      d.true_dvy = truth.dvy_dt, d.true_dyaw_rate = truth.dyaw_rate_dt;
      samples.push_back(d);
      in_force = row.command;
      measured.push(row.time, row.measured.vx, row.measured.vy, row.measured.yaw_rate,
                    row.measured.ay);
      true_signals.push(row.time, truth.vx, truth.vy, truth.yaw_rate, truth.ay);
    };
    const std::string run_dir =
        out_dir.empty() || run == 0
            ? out_dir
            : (std::filesystem::path(out_dir) / ("restart_" + std::to_string(run))).string();
    RaceOutcome raced = runRace(track, params, race, laps_left, run_dir, hooks);
    const int completed = static_cast<int>(raced.lap_times_s.size());
    const bool ended_early = completed < laps_left;
    // The sensor pipeline on the run's samples, and the same pipeline on the truth (noise
    // off): each run is a stretch of its own.
    if (samples.size() >= 2) {
      std::vector<DataSample> truth = samples;
      applyTargets(smoothTargets(measured, period, config.targets), samples.data(), samples.size());
      applyTargets(smoothTargets(true_signals, period, config.targets), truth.data(), truth.size());
      outcome.samples.insert(outcome.samples.end(), samples.begin(), samples.end());
      noise_free.insert(noise_free.end(), truth.begin(), truth.end());
    }
    outcome.laps_completed += completed;
    wall_time_s += raced.wall_time_s;
    outcome.max_track_violation_m =
        std::max(outcome.max_track_violation_m, raced.max_track_violation_m);
    if (run == 0) outcome.race = std::move(raced);
    const int driven = completed + (ended_early ? 1 : 0);  // the lost lap counts as driven
    laps_before += driven;
    laps_left -= driven;
    if (!ended_early || !config.restart_after_crash) break;
    if (laps_left > 0) ++outcome.restarts;
  }
  if (outcome.samples.size() < 2) throw std::runtime_error("collect: the run gave no data");
  outcome.rmse_dvy = rmse(outcome.samples, &DataSample::dvy, &DataSample::true_dvy);
  outcome.rmse_dyaw_rate =
      rmse(outcome.samples, &DataSample::dyaw_rate, &DataSample::true_dyaw_rate);
  outcome.rmse_dvy_noise_free = rmse(noise_free, &DataSample::dvy, &DataSample::true_dvy);
  outcome.rmse_dyaw_rate_noise_free =
      rmse(noise_free, &DataSample::dyaw_rate, &DataSample::true_dyaw_rate);

  if (!out_dir.empty()) {
    const std::filesystem::path out(out_dir);
    writeDataset((out / "dataset.csv").string(), outcome.samples);
    const nlohmann::json summary = {
        {"track", track.name()},
        {"laps_requested", laps},
        {"laps_completed", outcome.laps_completed},
        {"restarts", outcome.restarts},
        {"lap_times_s", outcome.race.lap_times_s},
        {"seed", seed},
        {"samples", outcome.samples.size()},
        {"crashed", outcome.laps_completed < laps},
        {"max_track_violation_m", outcome.max_track_violation_m},
        {"target_rmse",
         {{"sensors", {{"dvy", outcome.rmse_dvy}, {"dyaw_rate", outcome.rmse_dyaw_rate}}},
          {"noise_free",
           {{"dvy", outcome.rmse_dvy_noise_free},
            {"dyaw_rate", outcome.rmse_dyaw_rate_noise_free}}}}},
        {"wall_time_s", wall_time_s}};
    // The race runner wrote its own summary.json: the collection's replaces it.
    writeFileAtomically((out / "summary.json").string(),
                        [&](std::ostream& file) { file << summary.dump(2) << '\n'; });
  }
  return outcome;
}

}  // namespace kart::experiments
