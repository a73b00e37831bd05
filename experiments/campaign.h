#pragma once
// Campaigns: a base experiment and sweeps over any of its settings, run as isolated
// processes (`kart experiment`), resumable, and gathered into one table (docs/campaigns.md).
//
//   name: t_nn_sweep
//   timeout_s: 1800
//   base: {collect_laps: 10, race: {controller: gp}}   # an ExperimentConfig
//   sweep: {train.t_nn_dvy: [10, 30, 100]}             # a product of lists
//   cases: [{name: paper}, {name: sod, race.gp.mode: sod}]  # and/or explicit cases
//
// The runs are the cases (one empty case if there are none) times the product of the sweep
// lists, in that order; dotted keys address the experiment's settings.

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/range.h"

namespace kart {
class DirectoryLock;
}  // namespace kart

namespace kart::experiments {

/// One run of a campaign.
struct CampaignRun {
  std::string id;    ///< "000", "001", ...: its directory DIR/runs/ID
  std::string name;  ///< its case's name ("" without cases)
  /// The case's and the sweep's settings of this run: dotted key, value as YAML text.
  std::vector<std::pair<std::string, std::string>> settings;
  /// The experiment config in full (DIR/runs/ID/run.yaml), paths made absolute. A run on
  /// disk belongs to this campaign only if its run.yaml is this text.
  std::string spec;
  /// The key of its inputs (experimentKey: the spec with the files it names counted by their
  /// contents); a result on disk is this run's only if it records this key.
  std::string key;

  /// "name, key=value, ..." for messages.
  std::string label() const;
};

/// What each Slurm array task asks for (the campaign's `slurm` section; flags override).
struct SlurmSettings {
  std::string partition;  ///< "": the cluster's default partition
  /// Wall-time limit of a task [min]; 0: the campaign's timeout_s, rounded up.
  int time_limit_min = 0;
  int cpus_per_task = 1;
  std::string memory;    ///< sbatch --mem, e.g. "4G"; "": the cluster's default
  int max_parallel = 0;  ///< > 0: at most this many tasks at once (--array=...%N)
  /// More sbatch options, verbatim (e.g. "--account=kart", "--qos=short").
  std::vector<std::string> sbatch_options;

  template <class Visitor>
  void visit(Visitor& v) {
    v("partition", partition, "partition of the tasks; empty: the cluster's default");
    v("time_limit_min", time_limit_min, "wall-time limit per task [min]; 0: from timeout_s",
      Range{0, 1e6});
    v("cpus_per_task", cpus_per_task, "CPUs per task", Range{1, 1024});
    v("memory", memory, "memory per task (sbatch --mem, e.g. 4G); empty: the default");
    v("max_parallel", max_parallel, "> 0: at most this many tasks at once", Range{0, 1e6});
    v("sbatch_options", sbatch_options, "more sbatch options, verbatim");
  }
};

/// Throws InputError (at `source`:`line`) for settings Slurm cannot take.
void validateSlurmSettings(const SlurmSettings& slurm, const std::string& source, int line);

/// The most runs a campaign may have (cases times the sweep's combinations).
inline constexpr std::size_t kMaxCampaignRuns = 100000;
/// A campaign's timeout_s (and `--timeout`) [s]: up to a week.
inline constexpr Range kCampaignTimeoutRange = Range::above(0, 604800);
/// A campaign's jobs (and `--jobs`): local workers.
inline constexpr Range kCampaignJobsRange = Range{1, 256};

/// A campaign as planned from its config file.
struct Campaign {
  std::string source;                   ///< the config file
  std::string name;                     ///< its `name`, else the file's stem
  double timeout_s = 3600.0;            ///< a run still going after this is stopped and failed [s]
  int jobs = 1;                         ///< local workers (kart campaign --jobs overrides)
  bool has_cases = false;               ///< whether the config lists cases (the table shows names)
  std::vector<std::string> swept_keys;  ///< every key a case or the sweep sets, in order
  std::vector<std::string> sweep_keys;  ///< of those, the sweep's (its product's)
  SlurmSettings slurm;                  ///< for kart campaign --backend slurm
  std::vector<CampaignRun> runs;
};

/// Reads and plans the campaign at `path`: every run's experiment is built and validated,
/// and the tracks and GP model files it names must load. Throws InputError naming the file,
/// the line and the key (and the run, for a problem of one run).
Campaign loadCampaign(const std::string& path);

/// Where a run stands on disk.
struct RunRecord {
  enum class State { kPending, kDone, kFailed } state = State::kPending;
  std::string reason;        ///< why it failed
  double wall_time_s = 0.0;  ///< of a finished run
};

/// The run's directory under `out_dir`.
std::string runDirectory(const std::string& out_dir, const CampaignRun& run);

/// The run's record: done or failed if DIR/runs/ID/run.yaml is its spec and result.json
/// says so, else pending (absent, half-written, or of another campaign config).
RunRecord readRunRecord(const std::string& out_dir, const CampaignRun& run);

/// Records a run that did not finish (result.json, atomically).
void writeFailedRun(const std::string& out_dir, const CampaignRun& run, const std::string& reason,
                    double wall_time_s);

/// The runs a start of the campaign runs: the pending ones, and the failed ones if
/// `retry_failed`; the others are counted.
struct RunSelection {
  std::vector<const CampaignRun*> to_run;
  int already_done = 0;  ///< runs found done or failed (and not retried)
  int failed = 0;        ///< of those, the failed
};
RunSelection selectRuns(const Campaign& campaign, const std::string& out_dir, bool retry_failed);

/// Creates DIR/runs and writes DIR/campaign.yaml (a copy of the config) and
/// DIR/campaign.json (the config's absolute path and the working directory it was planned
/// in, for kart campaign --status). Throws InputError if `out_dir` is unusable.
void prepareCampaignDirectory(const Campaign& campaign, const std::string& out_dir);

/// Plans the campaign recorded in DIR/campaign.json again (from its working directory),
/// as `kart campaign --status` and the Slurm back-end's last job do.
Campaign loadCampaignOf(const std::string& out_dir);

/// Empties the run's directory (a half-written run, a failed one retried, another config's)
/// and writes its run.yaml; the `kart experiment` command line that runs it.
std::vector<std::string> prepareRun(const std::string& out_dir, const CampaignRun& run,
                                    const std::string& kart_executable);

/// The last non-empty line of a log file, for a failed run's reason ("" if none).
std::string lastLogLine(const std::string& path);

/// How `runCampaignLocally` runs.
struct LocalRunOptions {
  int jobs = 1;                 ///< runs at once
  double timeout_s = 0.0;       ///< > 0: overrides the campaign's timeout_s
  bool retry_failed = false;    ///< run failed runs again (else they stay recorded as failed)
  std::string kart_executable;  ///< the `kart` to run `kart experiment` with
  /// Shows progress (tty: a bar with ETA; else a line per finished run).
  bool show_progress = true;
};

/// What a local campaign did.
struct LocalRunSummary {
  int already_done = 0;      ///< runs found complete (or failed) and skipped
  int ran = 0, failed = 0;   ///< runs started now, and how many of all runs are failed
  bool interrupted = false;  ///< stopped by SIGINT/SIGTERM; running runs were stopped
};

/// Runs the campaign's pending runs on a pool of local processes, each
/// `kart experiment --config DIR/runs/ID/run.yaml --out DIR/runs/ID` with its output in
/// DIR/runs/ID/log.txt, and rewrites the table after each run. A second campaign on the
/// same directory is refused (a lock file). Throws InputError if `out_dir` is unusable.
LocalRunSummary runCampaignLocally(const Campaign& campaign, const std::string& out_dir,
                                   const LocalRunOptions& options);

/// How `submitCampaignToSlurm` submits.
struct SlurmSubmitOptions {
  SlurmSettings slurm;          ///< the task's resources (the campaign's, with flags applied)
  double timeout_s = 0.0;       ///< > 0: overrides the campaign's timeout_s (for the time limit)
  bool retry_failed = false;    ///< submit the failed runs again
  bool figures = true;          ///< the last job draws the figures
  std::string kart_executable;  ///< the `kart` the tasks run (on a shared file system)
};

/// What a submission did.
struct SlurmSubmission {
  std::string array_job;   ///< the job array's id ("" if nothing was left to run)
  std::string finish_job;  ///< the job that gathers the table after the array
  int submitted = 0;       ///< runs submitted (one array task each)
  int already_done = 0;    ///< runs found done or failed (and not retried)
};

/// Submits the campaign's pending runs to Slurm as one job array, one task per run
/// (`kart experiment`, as a local worker runs it), plus a job, after the whole array, that
/// records the tasks that ended without a result as failed and writes the table (and
/// figures): `kart campaign --finish DIR`. The job scripts are DIR/slurm/*.sh, the
/// submissions DIR/slurm/submissions.json. Refused (InputError) while an earlier
/// submission of the directory is queued or running, and if sbatch fails.
SlurmSubmission submitCampaignToSlurm(const Campaign& campaign, const std::string& out_dir,
                                      const SlurmSubmitOptions& options);

/// Whether any job of the directory's Slurm submissions is still queued or running.
bool slurmJobsActive(const std::string& out_dir);

/// Takes a campaign directory for a local run or a Slurm submission: creates it, locks it
/// (held until the lock is destroyed), refuses it while a Slurm submission of it is active,
/// and prepares it (prepareCampaignDirectory). Throws InputError if it is busy or unusable.
std::unique_ptr<DirectoryLock> claimCampaignDirectory(const Campaign& campaign,
                                                      const std::string& out_dir);

/// Records the runs the latest Slurm submission gave no result for as failed (with the
/// reason: the task's exit status and its log's last line, or that it was stopped before it
/// ended), and writes the table. The number of failed runs of the campaign.
int finishSlurmCampaign(const Campaign& campaign, const std::string& out_dir);

/// Where each run of a campaign directory stands, for kart campaign --status.
struct CampaignStatus {
  int done = 0, failed = 0, running = 0, queued = 0, pending = 0;
  std::vector<std::string> details;  ///< one line per running, queued or failed run
};
CampaignStatus campaignStatus(const Campaign& campaign, const std::string& out_dir);

/// Draws a result's figures: from RESULT/table.csv into RESULT/figures; false if it failed
/// (it said why).
using CampaignFigures = std::function<bool(const std::string& result_dir)>;

/// Writes the campaign's result, whole (a ResultSet, common/output_directory.h): table.csv
/// and table.md, one row per run with its settings, status, laps, lap times, violation,
/// one-step RMSE, solve times, GP RMSE and wall time; with `figures` also figures/ of the
/// same table. False if the figures failed (the table is then written without them).
bool writeCampaignTable(const Campaign& campaign, const std::string& out_dir,
                        const CampaignFigures& figures = {});

}  // namespace kart::experiments
