// `kart campaign` (a sweep of experiments, run on a local pool or submitted to Slurm, and
// the status of a campaign directory) and `kart experiment` (one of its runs: collect,
// train, race as its config says).

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"
#include "common/config.h"
#include "common/input_error.h"
#include "experiments/campaign.h"
#include "experiments/commands.h"
#include "experiments/experiment.h"

namespace kart::cli {

/// Where a campaign's runs run.
enum class CampaignBackend {
  kLocal,  ///< a pool of worker processes here
  kSlurm,  ///< an array job on a Slurm cluster (docs/slurm.md)
};

}  // namespace kart::cli

namespace kart {
template <>
struct EnumNames<cli::CampaignBackend> {
  static constexpr std::pair<cli::CampaignBackend, std::string_view> kValues[] = {
      {cli::CampaignBackend::kLocal, "local"}, {cli::CampaignBackend::kSlurm, "slurm"}};
};
}  // namespace kart

namespace kart::cli {
namespace {

struct CampaignOptions {
  std::string config, out;
  CampaignBackend backend = CampaignBackend::kLocal;
  int jobs = 0;
  double timeout_s = 0.0;
  bool retry_failed = false;
  bool figures = true;
  // Slurm: flags over the config's `slurm` section.
  std::string partition, memory;
  int time_limit_min = 0, cpus_per_task = 0, max_parallel = -1;
  bool wait = false;
  std::string status_dir, finish_dir;
};

std::string kartExecutable() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

/// The figure script: $KART_CAMPAIGN_SCRIPT, else the source tree's.
std::string figureScript() {
  if (const char* path = std::getenv("KART_CAMPAIGN_SCRIPT")) return path;
  return KART_CAMPAIGN_SCRIPT;
}

/// Writes the campaign's result again with its figures (drawn from its table); false if
/// the figures failed (the script said why; the table is written).
bool writeResultWithFigures(const experiments::Campaign& campaign, const std::string& out_dir) {
  return experiments::writeCampaignTable(campaign, out_dir, [&](const std::string& result) {
    std::vector<std::string> args = {figurePython()};
    args.insert(args.end(), {figureScript(), "--table", result + "/table.csv", "--out",
                             result + "/figures", "--keys"});
    args.insert(args.end(), campaign.swept_keys.begin(), campaign.swept_keys.end());
    args.emplace_back("--sweep-keys");
    args.insert(args.end(), campaign.sweep_keys.begin(), campaign.sweep_keys.end());
    ChildProcess script(args, "");
    return script.waitInterruptibly().success();
  });
}

/// The summary line of a finished campaign and its exit status: 1 if runs failed or the
/// figures did.
void finishMessage(const experiments::Campaign& campaign, const std::string& out_dir, int failed,
                   const std::string& how, bool figures, bool figures_ok) {
  std::cout << "campaign " << campaign.name << ": " << campaign.runs.size() - failed << "/"
            << campaign.runs.size() << " runs done (" << how << "), " << failed << " failed -> "
            << out_dir << "/table.md, table.csv" << (figures ? ", figures/" : "") << "\n";
  if (failed > 0) {
    std::cerr << "kart: campaign: " << failed << " run(s) failed; their reasons are in " << out_dir
              << "/table.md (kart campaign --retry-failed runs them again)\n";
    throw ExitCode{1};
  }
  if (!figures_ok) {
    std::cerr << "kart: campaign: the figures failed (the table is written)\n";
    throw ExitCode{1};
  }
}

void printStatus(const experiments::Campaign& campaign, const std::string& out_dir) {
  const experiments::CampaignStatus status = experiments::campaignStatus(campaign, out_dir);
  for (const std::string& line : status.details) std::cout << "  " << line << "\n";
  std::cout << "campaign " << campaign.name << ": " << campaign.runs.size()
            << " runs: " << status.done << " done, " << status.running << " running, "
            << status.queued << " queued, " << status.failed << " failed, " << status.pending
            << " pending -> " << out_dir << "\n";
}

void submitToSlurm(const experiments::Campaign& campaign, const CampaignOptions& options) {
  experiments::SlurmSubmitOptions submit;
  submit.slurm = campaign.slurm;
  if (!options.partition.empty()) submit.slurm.partition = options.partition;
  if (!options.memory.empty()) submit.slurm.memory = options.memory;
  if (options.time_limit_min > 0) submit.slurm.time_limit_min = options.time_limit_min;
  if (options.cpus_per_task > 0) submit.slurm.cpus_per_task = options.cpus_per_task;
  if (options.max_parallel >= 0) submit.slurm.max_parallel = options.max_parallel;
  submit.timeout_s = options.timeout_s;
  submit.retry_failed = options.retry_failed;
  submit.figures = options.figures;
  submit.kart_executable = kartExecutable();
  const experiments::SlurmSubmission submission =
      experiments::submitCampaignToSlurm(campaign, options.out, submit);
  if (submission.submitted == 0) {
    std::cout << "campaign " << campaign.name << ": nothing to submit, " << submission.already_done
              << " runs found done or failed\n";
  } else {
    std::cout << "campaign " << campaign.name << ": " << submission.submitted
              << " run(s) submitted as Slurm job array " << submission.array_job
              << ", the table after it in job " << submission.finish_job << " ("
              << submission.already_done << " found done or failed) -> " << options.out << "\n";
  }
  if (!options.wait) return;
  // Until Slurm holds none of the directory's jobs; then the finish job has written the table.
  std::string last;
  while (experiments::slurmJobsActive(options.out)) {
    const experiments::CampaignStatus s = experiments::campaignStatus(campaign, options.out);
    std::ostringstream line;
    line << "campaign: " << s.done << " done, " << s.running << " running, " << s.queued
         << " queued, " << s.failed << " failed";
    if (line.str() != last) std::cout << line.str() << std::endl;
    last = line.str();
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  int failed = 0;
  for (const auto& run : campaign.runs) {
    failed +=
        experiments::readRunRecord(options.out, run).state == experiments::RunRecord::State::kFailed
            ? 1
            : 0;
  }
  const bool figures_ok =
      !options.figures || std::filesystem::exists(std::filesystem::path(options.out) / "figures");
  finishMessage(campaign, options.out, failed,
                std::to_string(submission.submitted) + " run on Slurm", options.figures,
                figures_ok);
}

void runCampaign(const CampaignOptions& options) {
  if (!options.status_dir.empty()) {
    printStatus(experiments::loadCampaignOf(options.status_dir), options.status_dir);
    return;
  }
  if (!options.finish_dir.empty()) {
    const experiments::Campaign campaign = experiments::loadCampaignOf(options.finish_dir);
    const int failed = experiments::finishSlurmCampaign(campaign, options.finish_dir);
    const bool figures_ok =
        !options.figures || writeResultWithFigures(campaign, options.finish_dir);
    finishMessage(campaign, options.finish_dir, failed, "gathered", options.figures, figures_ok);
    return;
  }
  if (options.config.empty() || options.out.empty()) {
    throw InputError("kart campaign", 0, "", "--config and --out are required (or --status DIR)");
  }
  const experiments::Campaign campaign = experiments::loadCampaign(options.config);
  if (options.backend == CampaignBackend::kSlurm) {
    submitToSlurm(campaign, options);
    return;
  }
  experiments::LocalRunOptions run;
  run.jobs = options.jobs > 0 ? options.jobs : campaign.jobs;
  run.timeout_s = options.timeout_s;
  run.retry_failed = options.retry_failed;
  run.kart_executable = kartExecutable();
  const experiments::LocalRunSummary summary =
      experiments::runCampaignLocally(campaign, options.out, run);
  if (summary.interrupted) throw ExitCode{130};
  const bool figures_ok = !options.figures || writeResultWithFigures(campaign, options.out);
  finishMessage(campaign, options.out, summary.failed,
                std::to_string(summary.ran) + " run now, " + std::to_string(summary.already_done) +
                    " found done or failed",
                options.figures, figures_ok);
}

struct ExperimentOptions {
  std::string config, out;
};

void runExperimentCommand(const ExperimentOptions& options) {
  experiments::ExperimentConfig config;
  loadConfigFile(options.config, config);
  experiments::runExperiment(config, options.config, options.out);
}

}  // namespace

void registerCampaignCommands(CLI::App& app) {
  auto campaign = std::make_shared<CampaignOptions>();
  CLI::App* command = app.add_subcommand(
      "campaign",
      "run a sweep of experiments in parallel (locally or on Slurm), resumable: DIR/table.md, "
      "table.csv, figures/");
  command->add_option("--config", campaign->config, "campaign YAML (docs/campaigns.md)");
  command->add_option("--out", campaign->out, "campaign directory (started again: resumes)");
  addEnumOption(*command, "--backend", campaign->backend,
                "local (a pool here) or slurm (docs/slurm.md)");
  command->add_option("--status", campaign->status_dir,
                      "show where the runs of campaign directory DIR stand, and exit");
  command->add_option("--finish", campaign->finish_dir,
                      "record DIR's Slurm tasks that ended without a result, write its table "
                      "(the last job of a Slurm submission runs this)");
  command->add_option("--partition", campaign->partition, "slurm: partition of the tasks");
  addNumberOption(*command, "--time-limit", campaign->time_limit_min,
                  "slurm: minutes per task (default: from the timeout)", Range{1, 1e6});
  addNumberOption(*command, "--cpus", campaign->cpus_per_task, "slurm: CPUs per task (default 1)",
                  Range{1, 1024});
  command->add_option("--mem", campaign->memory, "slurm: memory per task, e.g. 4G");
  addNumberOption(*command, "--max-parallel", campaign->max_parallel,
                  "slurm: at most this many tasks at once (0: no limit)", Range{0, 1e6});
  command->add_flag("--wait", campaign->wait, "slurm: wait until the table is written");
  addNumberOption(*command, "--jobs", campaign->jobs,
                  "runs at once (default: the config's jobs, 1)", experiments::kCampaignJobsRange);
  addNumberOption(*command, "--timeout", campaign->timeout_s,
                  "seconds a run may take (default: the config's timeout_s)",
                  experiments::kCampaignTimeoutRange);
  command->add_flag("--retry-failed", campaign->retry_failed, "run the failed runs again");
  command->add_flag("!--no-figures", campaign->figures, "write the table only");
  command->callback([campaign]() { runCampaign(*campaign); });

  auto experiment = std::make_shared<ExperimentOptions>();
  CLI::App* one = app.add_subcommand(
      "experiment", "one experiment (a campaign's run): collect, train and race as configured");
  one->add_option("--config", experiment->config, "experiment YAML (docs/campaigns.md)")
      ->required();
  one->add_option("--out", experiment->out, "output directory")->required();
  one->callback([experiment]() { runExperimentCommand(*experiment); });
}

}  // namespace kart::cli
