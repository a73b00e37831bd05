// The Slurm back-end of `kart campaign`: the pending runs as one job array (a task per run,
// each the `kart experiment` a local worker runs), and a job after it that gathers the table.
// Slurm schedules; we write the job scripts, submit them and read the results from the
// shared campaign directory (docs/slurm.md).

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/child_process.h"
#include "common/directory_lock.h"
#include "common/input_error.h"
#include "common/json_file.h"
#include "common/output_directory.h"
#include "experiments/campaign.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;

/// `text` quoted for bash.
std::string shellQuote(const std::string& text) {
  std::ostringstream out;
  out << '\'';
  for (const char c : text) {
    if (c == '\'') {
      out << "'\\''";
    } else {
      out << c;
    }
  }
  out << '\'';
  return out.str();
}

std::string shellLine(const std::vector<std::string>& argv) {
  std::ostringstream line;
  for (std::size_t i = 0; i < argv.size(); ++i) line << (i > 0 ? " " : "") << shellQuote(argv[i]);
  return line.str();
}

fs::path slurmDirectory(const std::string& out_dir) { return fs::path(out_dir) / "slurm"; }
fs::path submissionsPath(const std::string& out_dir) {
  return slurmDirectory(out_dir) / "submissions.json";
}

nlohmann::json readSubmissions(const std::string& out_dir) {
  if (!fs::exists(submissionsPath(out_dir))) return nlohmann::json::array();
  nlohmann::json all = readJsonFile(submissionsPath(out_dir).string());
  if (!all.is_array()) {
    throw InputError(submissionsPath(out_dir).string(), 0, "", "expected a list of submissions");
  }
  return all;
}

/// Runs a Slurm command; its output. Throws InputError (one line, with Slurm's message) if
/// it cannot be run or fails.
std::string slurmCommand(const std::vector<std::string>& argv) {
  std::string output;
  const ExitStatus status = runCommand(argv, &output);
  if (!status.success()) {
    std::string message = output;
    while (!message.empty() && (message.back() == '\n' || message.back() == '\r')) {
      message.pop_back();
    }
    if (status.code == 127 && status.signal == 0) {
      message = "cannot run " + argv[0] + ": " + message;
    }
    throw InputError(argv[0], 0, "", status.describe() + ": " + message);
  }
  return output;
}

/// The array tasks of `job` Slurm still knows as queued or running: task index -> state
/// ("PENDING", "RUNNING", ...). Empty when the job has ended (or squeue is unavailable).
std::map<int, std::string> activeTasks(const std::string& job) {
  std::string output;
  if (!runCommand({"squeue", "--noheader", "--array", "--jobs", job, "--format", "%K %T"}, &output)
           .success()) {
    return {};
  }
  std::map<int, std::string> tasks;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream fields(line);
    std::string index, state;
    if (!(fields >> index >> state)) continue;
    try {
      tasks[std::stoi(index)] = state;
    } catch (const std::exception&) {
      tasks[-1] = state;  // a job that is not an array (the finish job)
    }
  }
  return tasks;
}

/// The job script of the array: task i runs `ids[i]`.
std::string arrayScript(const Campaign& campaign, const std::string& out_dir,
                        const std::vector<const CampaignRun*>& runs,
                        const SlurmSubmitOptions& options, int time_limit_min) {
  const SlurmSettings& slurm = options.slurm;
  const std::string dir = fs::absolute(out_dir).lexically_normal().string();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# kart campaign " << campaign.name << ": one array task per run (docs/slurm.md).\n"
    << "# Written by kart campaign --backend slurm; task i runs the i-th run listed below.\n"
    << "#SBATCH --job-name=" << shellQuote("kart-" + campaign.name) << "\n"
    << "#SBATCH --array=0-" << runs.size() - 1;
  if (slurm.max_parallel > 0) s << '%' << slurm.max_parallel;
  s << "\n"
    << "#SBATCH --output=" << shellQuote(dir + "/slurm/task_%A_%a.out") << "\n"
    << "#SBATCH --chdir=" << shellQuote(fs::current_path().string()) << "\n"
    << "#SBATCH --time=" << time_limit_min << "\n"
    << "#SBATCH --cpus-per-task=" << slurm.cpus_per_task << "\n";
  if (!slurm.partition.empty()) s << "#SBATCH --partition=" << shellQuote(slurm.partition) << "\n";
  if (!slurm.memory.empty()) s << "#SBATCH --mem=" << shellQuote(slurm.memory) << "\n";
  for (const std::string& option : slurm.sbatch_options) s << "#SBATCH " << option << "\n";
  s << "set -u\n"
    << "# The runs may write inside the campaign's directory (common/output_directory.h).\n"
    << "export " << DirectoryLock::kOwnerVariable << "="
    << shellQuote(fs::weakly_canonical(fs::absolute(out_dir)).string()) << "\n"
    << "ids=(";
  for (const CampaignRun* run : runs) s << (run == runs.front() ? "" : " ") << run->id;
  s << ")\n"
    << "id=${ids[$SLURM_ARRAY_TASK_ID]}\n"
    << "run=" << shellQuote(dir + "/runs") << "/$id\n"
    << "echo \"$SLURM_ARRAY_JOB_ID $SLURM_ARRAY_TASK_ID $(hostname)\" >\"$run/slurm_task\"\n"
    << "# What a local worker runs:\n"
    << shellLine({options.kart_executable, "experiment", "--config"}) << " \"$run/run.yaml\" --out"
    << " \"$run\" >>\"$run/log.txt\" 2>&1\n"
    << "status=$?\n"
    << "echo \"$status\" >\"$run/exit_status\"\n"
    << "exit \"$status\"\n";
  return s.str();
}

/// The job script that gathers the table once the array has ended, however it ended.
std::string finishScript(const Campaign& campaign, const std::string& out_dir,
                         const SlurmSubmitOptions& options) {
  const std::string dir = fs::absolute(out_dir).lexically_normal().string();
  std::vector<std::string> command = {options.kart_executable, "campaign", "--finish", dir};
  if (!options.figures) command.emplace_back("--no-figures");
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# kart campaign " << campaign.name << ": the table, once the array has ended.\n"
    << "#SBATCH --job-name=" << shellQuote("kart-" + campaign.name + "-table") << "\n"
    << "#SBATCH --output=" << shellQuote(dir + "/slurm/finish_%j.out") << "\n"
    << "#SBATCH --chdir=" << shellQuote(fs::current_path().string()) << "\n"
    << "#SBATCH --time=10\n"
    << "#SBATCH --cpus-per-task=1\n";
  if (!options.slurm.partition.empty()) {
    s << "#SBATCH --partition=" << shellQuote(options.slurm.partition) << "\n";
  }
  for (const std::string& option : options.slurm.sbatch_options) s << "#SBATCH " << option << "\n";
  s << shellLine(command) << "\n";
  return s.str();
}

/// The job id sbatch --parsable printed ("123" or "123;cluster").
std::string jobIdOf(const std::string& output) {
  std::string id = output.substr(0, output.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw InputError("sbatch", 0, "", "unexpected output: " + output);
  }
  return id;
}

/// Why a task ended without a result, from the files it left.
std::string taskFailure(const std::string& out_dir, const CampaignRun& run) {
  const fs::path dir(runDirectory(out_dir, run));
  const std::string log = lastLogLine((dir / "log.txt").string());
  std::ifstream exit_file(dir / "exit_status");
  int code = -1;
  if (exit_file >> code) {
    if (code == 0) return "ended without result.json: " + log;
    ExitStatus status;
    if (code > 128) {
      status.signal = code - 128;
    } else {
      status.code = code;
    }
    return status.describe() + ": " + log;
  }
  if (!fs::exists(dir / "slurm_task")) return "the Slurm task never started (cancelled)";
  return "the Slurm task was stopped before it ended (time limit, scancel or node failure)" +
         (log.empty() ? std::string() : ": " + log);
}

}  // namespace

bool slurmJobsActive(const std::string& out_dir) {
  for (const nlohmann::json& submission : readSubmissions(out_dir)) {
    for (const char* key : {"array_job", "finish_job"}) {
      if (submission.contains(key) && !activeTasks(submission[key].get<std::string>()).empty()) {
        return true;
      }
    }
  }
  return false;
}

std::unique_ptr<DirectoryLock> claimCampaignDirectory(const Campaign& campaign,
                                                      const std::string& out_dir) {
  if (DirectoryLock::held(out_dir)) {
    throw InputError(out_dir, 0, "", "another kart campaign is running in this directory");
  }
  claimResumableOutput(out_dir, OutputKind::kCampaign);
  auto lock = std::make_unique<DirectoryLock>(out_dir);
  if (slurmJobsActive(out_dir)) {
    throw InputError(out_dir, 0, "",
                     "a Slurm submission of this directory is queued or running (kart campaign "
                     "--status " +
                         out_dir + "; scancel to stop it)");
  }
  prepareCampaignDirectory(campaign, out_dir);
  return lock;
}

SlurmSubmission submitCampaignToSlurm(const Campaign& campaign, const std::string& out_dir,
                                      const SlurmSubmitOptions& options) {
  validateSlurmSettings(options.slurm, "kart campaign", 0);
  // No local campaign, no other submission meanwhile.
  const std::unique_ptr<DirectoryLock> lock = claimCampaignDirectory(campaign, out_dir);
  fs::create_directories(slurmDirectory(out_dir));
  const RunSelection selection = selectRuns(campaign, out_dir, options.retry_failed);
  SlurmSubmission submission;
  submission.already_done = selection.already_done;
  if (selection.to_run.empty()) {
    writeCampaignTable(campaign, out_dir);
    return submission;
  }
  for (const CampaignRun* run : selection.to_run) {
    prepareRun(out_dir, *run, options.kart_executable);
  }
  writeCampaignTable(campaign, out_dir);

  const double timeout_s = options.timeout_s > 0.0 ? options.timeout_s : campaign.timeout_s;
  const int time_limit_min = options.slurm.time_limit_min > 0
                                 ? options.slurm.time_limit_min
                                 : static_cast<int>(std::ceil(timeout_s / 60.0));
  const int number = static_cast<int>(readSubmissions(out_dir).size()) + 1;
  const fs::path array_path = slurmDirectory(out_dir) / ("array_" + std::to_string(number) + ".sh");
  const fs::path finish_path =
      slurmDirectory(out_dir) / ("finish_" + std::to_string(number) + ".sh");
  writeFileAtomically(array_path.string(), [&](std::ostream& out) {
    out << arrayScript(campaign, out_dir, selection.to_run, options, time_limit_min);
  });
  writeFileAtomically(finish_path.string(),
                      [&](std::ostream& out) { out << finishScript(campaign, out_dir, options); });

  submission.array_job = jobIdOf(slurmCommand({"sbatch", "--parsable", array_path.string()}));
  submission.submitted = static_cast<int>(selection.to_run.size());
  try {
    submission.finish_job = jobIdOf(
        slurmCommand({"sbatch", "--parsable", "--dependency=afterany:" + submission.array_job,
                      finish_path.string()}));
  } catch (const InputError&) {
    std::string ignored;
    runCommand({"scancel", submission.array_job}, &ignored);  // nothing would gather it
    throw;
  }
  nlohmann::json all = readSubmissions(out_dir);
  nlohmann::json ids = nlohmann::json::array();
  for (const CampaignRun* run : selection.to_run) ids.push_back(run->id);
  all.push_back({{"array_job", submission.array_job},
                 {"finish_job", submission.finish_job},
                 {"runs", ids},
                 {"script", array_path.filename().string()}});
  writeFileAtomically(submissionsPath(out_dir).string(),
                      [&](std::ostream& out) { out << all.dump(2) << '\n'; });
  return submission;
}

int finishSlurmCampaign(const Campaign& campaign, const std::string& out_dir) {
  const nlohmann::json all = readSubmissions(out_dir);
  if (!all.empty()) {
    std::set<std::string> submitted;
    for (const nlohmann::json& id : all.back()["runs"]) submitted.insert(id.get<std::string>());
    for (const CampaignRun& run : campaign.runs) {
      if (submitted.count(run.id) == 0) continue;
      if (readRunRecord(out_dir, run).state == RunRecord::State::kPending) {
        writeFailedRun(out_dir, run, taskFailure(out_dir, run), 0.0);
      }
    }
  }
  writeCampaignTable(campaign, out_dir);
  int failed = 0;
  for (const CampaignRun& run : campaign.runs) {
    failed += readRunRecord(out_dir, run).state == RunRecord::State::kFailed ? 1 : 0;
  }
  return failed;
}

CampaignStatus campaignStatus(const Campaign& campaign, const std::string& out_dir) {
  // The latest submission's tasks Slurm still holds, by run id.
  std::map<std::string, std::string> slurm_state;
  const nlohmann::json all = readSubmissions(out_dir);
  if (!all.empty()) {
    const nlohmann::json& last = all.back();
    const std::map<int, std::string> tasks = activeTasks(last["array_job"].get<std::string>());
    for (const auto& [index, state] : tasks) {
      if (index >= 0 && index < static_cast<int>(last["runs"].size())) {
        slurm_state[last["runs"][static_cast<std::size_t>(index)].get<std::string>()] = state;
      }
    }
  }
  const bool local_running = DirectoryLock::held(out_dir);
  CampaignStatus status;
  for (const CampaignRun& run : campaign.runs) {
    const RunRecord record = readRunRecord(out_dir, run);
    if (record.state == RunRecord::State::kDone) {
      ++status.done;
      continue;
    }
    if (record.state == RunRecord::State::kFailed) {
      ++status.failed;
      status.details.push_back("failed  " + run.label() + ": " + record.reason);
      continue;
    }
    const auto slurm = slurm_state.find(run.id);
    const bool started = fs::exists(fs::path(runDirectory(out_dir, run)) / "log.txt");
    if (slurm != slurm_state.end() && slurm->second != "PENDING") {
      ++status.running;
      status.details.push_back("running " + run.label() + " (Slurm: " + slurm->second + ")");
    } else if (slurm != slurm_state.end()) {
      ++status.queued;
      status.details.push_back("queued  " + run.label());
    } else if (local_running && started) {
      ++status.running;
      status.details.push_back("running " + run.label());
    } else {
      ++status.pending;
    }
  }
  return status;
}

}  // namespace kart::experiments
