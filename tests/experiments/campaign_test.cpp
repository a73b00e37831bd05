// Planning a campaign from its YAML (runs, their order, settings, specs), its errors, and the
// run records on disk that make it resumable.

#include "experiments/campaign.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/config.h"
#include "experiments/experiment.h"
#include "tests/test_util/input_error_assertions.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kTrack = std::string(KART_SOURCE_DIR) + "/tracks/indoor180.csv";
const std::string kModel = std::string(KART_SOURCE_DIR) + "/models/gp/indoor180.json";

/// A scratch directory with a campaign file in it.
class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("kart_campaign_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) {
    const std::string path = (dir_ / "campaign.yaml").string();
    std::ofstream(path) << text;
    return path;
  }

  static ExperimentConfig parse(const CampaignRun& run) {
    ExperimentConfig config;
    readConfigText(run.spec, run.id, config);
    return config;
  }

  fs::path dir_;
};

TEST_F(CampaignTest, RunsAreTheCasesTimesTheSweepInOrder) {
  const std::string path = write("name: plan\nbase:\n  track: " + kTrack +
                                 "\n  laps: 2\n"
                                 "cases:\n"
                                 "  - name: nominal\n"
                                 "  - {name: gp, race.controller: gp, race.gp_model: " +
                                 kModel +
                                 "}\n"
                                 "sweep:\n"
                                 "  race.sim.sensors.seed: [3, 4]\n"
                                 "  race.ocp.weights.torque_vectoring: [0, 0.5]\n");
  const Campaign campaign = loadCampaign(path);
  EXPECT_EQ(campaign.name, "plan");
  EXPECT_TRUE(campaign.has_cases);
  ASSERT_EQ(campaign.runs.size(), 8u);
  EXPECT_EQ(campaign.swept_keys,
            (std::vector<std::string>{"race.controller", "race.gp_model", "race.sim.sensors.seed",
                                      "race.ocp.weights.torque_vectoring"}));
  EXPECT_EQ(campaign.sweep_keys, (std::vector<std::string>{"race.sim.sensors.seed",
                                                           "race.ocp.weights.torque_vectoring"}));
  // The last sweep key changes fastest; ids count up.
  const std::vector<std::pair<int, double>> expected = {{3, 0.0}, {3, 0.5}, {4, 0.0}, {4, 0.5}};
  for (std::size_t i = 0; i < campaign.runs.size(); ++i) {
    const CampaignRun& run = campaign.runs[i];
    EXPECT_EQ(run.id, "00" + std::to_string(i));
    EXPECT_EQ(run.name, i < 4 ? "nominal" : "gp");
    const ExperimentConfig config = parse(run);
    EXPECT_EQ(config.laps, 2);
    EXPECT_EQ(config.race.controller, i < 4 ? ControllerKind::kNominal : ControllerKind::kGp);
    EXPECT_EQ(config.race.sim.sensors.seed, expected[i % 4].first);
    EXPECT_EQ(config.race.ocp.weights.torque_vectoring, expected[i % 4].second);
    EXPECT_TRUE(fs::path(config.track).is_absolute());
  }
  EXPECT_EQ(campaign.runs[5].label(),
            "005: gp, race.controller=gp, race.gp_model=" + kModel +
                ", race.sim.sensors.seed=3, race.ocp.weights.torque_vectoring=0.5");
  // Settings the sweep does not touch keep the base's value; every spec is different.
  for (std::size_t i = 1; i < campaign.runs.size(); ++i) {
    EXPECT_NE(campaign.runs[i].spec, campaign.runs[i - 1].spec);
  }
}

TEST_F(CampaignTest, AMappingValueAndTheOnePlantReachEveryStage) {
  const std::string path =
      write("base: {track: " + kTrack +
            "}\n"
            "sweep:\n"
            "  mismatch: [{tyre_front_peak_scale: 0.85}, {mass_scale: 1.1}]\n");
  const Campaign campaign = loadCampaign(path);
  ASSERT_EQ(campaign.runs.size(), 2u);
  EXPECT_FALSE(campaign.has_cases);
  EXPECT_EQ(campaign.runs[0].settings[0].second, "{tyre_front_peak_scale: 0.85}");
  const ExperimentConfig first = parse(campaign.runs[0]);
  EXPECT_EQ(first.mismatch.tyre_front_peak_scale, 0.85);
  EXPECT_EQ(first.mismatch.mass_scale, 1.0);  // the rest of the mapping keeps its defaults
  EXPECT_EQ(parse(campaign.runs[1]).mismatch.mass_scale, 1.1);
}

TEST_F(CampaignTest, BadConfigsNameTheFileLineAndKey) {
  const std::string base = "base: {track: " + kTrack + "}\n";
  std::string path = write(base + "sweeps: {laps: [1]}\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 2, "sweeps", "unknown key"});
  path = write(base + "sweep:\n  race.gp.t_nn: [10, 20]\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "race.gp.t_nn", "unknown key"});
  path = write(base + "sweep:\n  laps: [1, two]\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "laps", "expected an integer"});
  path = write(base + "sweep:\n  laps: 3\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "sweep.laps", "non-empty list"});
  path = write("base: {track: " + kTrack + ", laps: 2}\nsweep:\n  laps.count: [1]\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "laps.count", "not a section"});
  path = write(base + "cases:\n  - {name: a, laps: 1}\nsweep:\n  laps: [2]\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 5, "laps", "set by both"});
  path = write(base + "cases:\n  - {name: a}\n  - {name: a}\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 4, "cases[1].name", "two cases"});
  path = write(base + "sweep:\n  race.sim.mismatch.mass_scale: [1.1]\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {path, 3, "race.sim.mismatch", "under `mismatch:`"});
  path = write("base:\n  track: " + kTrack + "\n  race: {solver: qp}\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {path, 3, "race.solver", "must be rti or ipopt, not 'qp'"});
  path = write("base:\n  track: /nonexistent/track.csv\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {"/nonexistent/track.csv", 0, "", "cannot open"});
  path = write(base + "sweep:\n  collect_laps: [2]\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {path, 0, "race.controller", "must be gp when collect_laps > 0"});
  path = write("base:\n  track: " + kTrack + "\n  timeout_s: 5\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "timeout_s", "unknown key"});
  path = write(base + "slurm:\n  cpus: 2\n");
  test::expectInputError([&] { loadCampaign(path); }, {path, 3, "slurm.cpus", "unknown key"});
  path = write(base + "slurm: {cpus_per_task: 0}\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {path, 2, "slurm.cpus_per_task", "must be in [1, 1024], not 0"});
  path = write(base + "slurm: {sbatch_options: [account=kart]}\n");
  test::expectInputError([&] { loadCampaign(path); },
                         {path, 2, "slurm.sbatch_options", "not one sbatch option"});
}

TEST_F(CampaignTest, ReadsTheSlurmSettings) {
  const std::string path =
      write("base: {track: " + kTrack +
            "}\nslurm:\n  partition: gpu\n  memory: 4G\n"
            "  max_parallel: 8\n  sbatch_options: [--account=kart, --qos=short]\n");
  const Campaign campaign = loadCampaign(path);
  EXPECT_EQ(campaign.slurm.partition, "gpu");
  EXPECT_EQ(campaign.slurm.memory, "4G");
  EXPECT_EQ(campaign.slurm.max_parallel, 8);
  EXPECT_EQ(campaign.slurm.cpus_per_task, 1);
  EXPECT_EQ(campaign.slurm.time_limit_min, 0);
  EXPECT_EQ(campaign.slurm.sbatch_options,
            (std::vector<std::string>{"--account=kart", "--qos=short"}));
}

TEST_F(CampaignTest, ARunIsDoneOnlyWithItsOwnSpecAndResult) {
  const std::string path = write("base: {track: " + kTrack + "}\nsweep: {laps: [1, 2]}\n");
  const Campaign campaign = loadCampaign(path);
  const std::string out = (dir_ / "out").string();
  const CampaignRun& run = campaign.runs[0];
  EXPECT_EQ(readRunRecord(out, run).state, RunRecord::State::kPending);
  const fs::path run_dir(runDirectory(out, run));
  EXPECT_EQ(run_dir, dir_ / "out" / "runs" / "000");
  fs::create_directories(run_dir);
  std::ofstream(run_dir / "run.yaml") << run.spec;
  EXPECT_EQ(readRunRecord(out, run).state, RunRecord::State::kPending);  // half-written
  // A result of other inputs (the track edited since, say: another key) is not this run's.
  std::ofstream(run_dir / "result.json") << R"({"status": "ok", "key": "0", "wall_time_s": 1})";
  EXPECT_EQ(readRunRecord(out, run).state, RunRecord::State::kPending);
  std::ofstream(run_dir / "result.json")
      << R"({"status": "ok", "key": ")" << run.key << R"(", "wall_time_s": 12.5})";
  const RunRecord done = readRunRecord(out, run);
  EXPECT_EQ(done.state, RunRecord::State::kDone);
  EXPECT_EQ(done.wall_time_s, 12.5);
  EXPECT_EQ(run.key, experimentKey([&] {
              ExperimentConfig config;
              readConfigText(run.spec, "spec", config);
              return config;
            }()));
  EXPECT_NE(run.key, campaign.runs[1].key);
  // The same directory holds another run's spec (the campaign's config changed): redo it.
  EXPECT_EQ(readRunRecord(out, campaign.runs[1]).state, RunRecord::State::kPending);
  std::ofstream(run_dir / "result.json") << R"({"status": "ok", )";  // truncated
  EXPECT_EQ(readRunRecord(out, run).state, RunRecord::State::kPending);
  writeFailedRun(out, run, "timed out after 5 s", 5.0);
  const RunRecord failed = readRunRecord(out, run);
  EXPECT_EQ(failed.state, RunRecord::State::kFailed);
  EXPECT_EQ(failed.reason, "timed out after 5 s");

  writeCampaignTable(campaign, out);
  std::ifstream table(dir_ / "out" / "table.csv");
  std::string header, first, second, extra;
  std::getline(table, header);
  std::getline(table, first);
  std::getline(table, second);
  EXPECT_EQ(header.rfind("run,laps,status,laps_completed,", 0), 0u) << header;
  EXPECT_EQ(first.rfind("000,1,failed,", 0), 0u) << first;
  EXPECT_NE(first.find("timed out after 5 s"), std::string::npos) << first;
  EXPECT_EQ(second.rfind("001,2,pending,", 0), 0u) << second;
  EXPECT_FALSE(std::getline(table, extra));
}

TEST(ExampleCampaigns, AllPlanFromTheProjectRoot) {
  // Their paths are relative to the working directory, as on the command line.
  const fs::path before = fs::current_path();
  fs::current_path(KART_SOURCE_DIR);
  const std::vector<std::pair<std::string, std::size_t>> examples = {
      {"paper_study", 3}, {"t_nn_sweep", 7}, {"grids", 6},     {"sensor_noise", 3},
      {"mismatch", 7},    {"gp_seeds", 12},  {"learning", 22}, {"learning_ablation", 48}};
  for (const auto& [name, runs] : examples) {
    const Campaign campaign = loadCampaign("experiments/configs/" + name + ".yaml");
    EXPECT_EQ(campaign.name, name);
    EXPECT_EQ(campaign.runs.size(), runs) << name;
  }
  const Campaign mismatch = loadCampaign("experiments/configs/mismatch.yaml");
  ExperimentConfig large;
  readConfigText(mismatch.runs[6].spec, "large, gp", large);
  EXPECT_EQ(large.mismatch.tyre_front_peak_scale, 0.85);  // through a YAML alias
  EXPECT_EQ(large.race.controller, ControllerKind::kGp);
  EXPECT_EQ(large.collect_laps, 10);
  EXPECT_EQ(large.learning.rounds, 2);  // the defaults learn
  ExperimentConfig paper;
  readConfigText(loadCampaign("experiments/configs/paper_study.yaml").runs[1].spec, "paper", paper);
  EXPECT_EQ(paper.learning.rounds, 0);  // the paper's pipeline: no rounds, no caution
  EXPECT_FALSE(paper.train.mirror);
  EXPECT_EQ(paper.race.gp.cautious.weight, 0.0);
  // A case's nested map replaces only the keys it names.
  ExperimentConfig still;
  readConfigText(loadCampaign("experiments/configs/learning_ablation.yaml").runs[24].spec,
                 "no exploration", still);
  EXPECT_EQ(still.learning.explore.perturbation.acc_std, 0.0);
  EXPECT_EQ(still.learning.explore.perturbation.correlation_s, 0.5);
  EXPECT_EQ(still.learning.explore.cautious.weight, 0.03);
  EXPECT_EQ(still.learning.rounds, 2);
  fs::current_path(before);
}

}  // namespace
}  // namespace kart::experiments
