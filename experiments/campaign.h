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

#include <string>
#include <utility>
#include <vector>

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

  /// "name, key=value, ..." for messages.
  std::string label() const;
};

/// A campaign as planned from its config file.
struct Campaign {
  std::string source;                   ///< the config file
  std::string name;                     ///< its `name`, else the file's stem
  double timeout_s = 3600.0;            ///< a run still going after this is stopped and failed [s]
  int jobs = 1;                         ///< local workers (kart campaign --jobs overrides)
  bool has_cases = false;               ///< whether the config lists cases (the table shows names)
  std::vector<std::string> swept_keys;  ///< every key a case or the sweep sets, in order
  std::vector<std::string> sweep_keys;  ///< of those, the sweep's (its product's)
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

/// Writes DIR/table.csv and DIR/table.md (atomically): one row per run with its settings,
/// status, laps, lap times, violation, one-step RMSE, solve times, GP RMSE and wall time.
void writeCampaignTable(const Campaign& campaign, const std::string& out_dir);

}  // namespace kart::experiments
