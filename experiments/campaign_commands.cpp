// `kart campaign` (a sweep of experiments, run on a local pool) and `kart experiment` (one
// of its runs: collect, train, race as its config says).

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/config.h"
#include "common/input_error.h"
#include "experiments/campaign.h"
#include "experiments/child_process.h"
#include "experiments/commands.h"
#include "experiments/experiment.h"

namespace kart::cli {
namespace {

struct CampaignOptions {
  std::string config, out;
  int jobs = 0;
  double timeout_s = 0.0;
  bool retry_failed = false;
  bool figures = true;
};

/// The figure script: $KART_CAMPAIGN_SCRIPT, else the source tree's.
std::string figureScript() {
  if (const char* path = std::getenv("KART_CAMPAIGN_SCRIPT")) return path;
  return KART_CAMPAIGN_SCRIPT;
}

/// Draws DIR/figures/ from DIR/table.csv; false if the script failed (it said why).
bool drawFigures(const experiments::Campaign& campaign, const std::string& out_dir) {
  std::vector<std::string> args = {figurePython()};
  args.insert(args.end(), {figureScript(), "--table", out_dir + "/table.csv", "--out",
                           out_dir + "/figures", "--keys"});
  args.insert(args.end(), campaign.swept_keys.begin(), campaign.swept_keys.end());
  args.emplace_back("--sweep-keys");
  args.insert(args.end(), campaign.sweep_keys.begin(), campaign.sweep_keys.end());
  experiments::ChildProcess script(args, "");
  return script.wait().success();
}

void runCampaign(const CampaignOptions& options) {
  const experiments::Campaign campaign = experiments::loadCampaign(options.config);
  experiments::LocalRunOptions run;
  run.jobs = options.jobs > 0 ? options.jobs : campaign.jobs;
  run.timeout_s = options.timeout_s;
  run.retry_failed = options.retry_failed;
  run.kart_executable = std::filesystem::read_symlink("/proc/self/exe").string();
  const experiments::LocalRunSummary summary =
      experiments::runCampaignLocally(campaign, options.out, run);
  if (summary.interrupted) throw ExitCode{130};
  const bool figures_ok = !options.figures || drawFigures(campaign, options.out);
  std::cout << "campaign " << campaign.name << ": " << campaign.runs.size() - summary.failed << "/"
            << campaign.runs.size() << " runs done (" << summary.ran << " run now, "
            << summary.already_done << " found done or failed), " << summary.failed << " failed -> "
            << options.out << "/table.md, table.csv" << (options.figures ? ", figures/" : "")
            << "\n";
  if (summary.failed > 0) {
    std::cerr << "kart: campaign: " << summary.failed << " run(s) failed; their reasons are in "
              << options.out << "/table.md (kart campaign --retry-failed runs them again)\n";
    throw ExitCode{1};
  }
  if (!figures_ok) {
    std::cerr << "kart: campaign: the figures failed (the table is written)\n";
    throw ExitCode{1};
  }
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
      "run a sweep of experiments in parallel, resumable: DIR/table.md, table.csv, "
      "figures/");
  command->add_option("--config", campaign->config, "campaign YAML (docs/campaigns.md)")
      ->required();
  command->add_option("--out", campaign->out, "campaign directory (started again: resumes)")
      ->required();
  command->add_option("--jobs", campaign->jobs, "runs at once (default: the config's jobs, 1)")
      ->check(CLI::PositiveNumber);
  command
      ->add_option("--timeout", campaign->timeout_s,
                   "seconds a run may take (default: the config's timeout_s)")
      ->check(CLI::PositiveNumber);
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
