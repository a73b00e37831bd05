// The local back-end of `kart campaign`: a pool of `kart experiment` processes.

#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "common/atomic_file.h"
#include "common/child_process.h"
#include "common/directory_lock.h"
#include "common/input_error.h"
#include "experiments/campaign.h"
#include "experiments/progress_bar.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void onStopSignal(int signal) { g_stop_signal = signal; }

/// SIGINT, SIGTERM and SIGHUP ask the pool to stop while it runs; the old handlers come back
/// after.
class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &action, &old_[i]);
  }
  ~StopSignals() {
    for (int i = 0; i < 3; ++i) sigaction(kSignals[i], &old_[i], nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3]{};
};

std::string duration(double seconds) {
  const auto s = static_cast<int>(std::lround(seconds));
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << " h ";
  if (s >= 60) out << (s / 60) % 60 << " min ";
  out << s % 60 << " s";
  return out.str();
}

struct ActiveRun {
  const CampaignRun* run = nullptr;
  std::unique_ptr<ChildProcess> child;
  Clock::time_point start;
  bool timed_out = false;
  Clock::time_point stop_sent;
};

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

LocalRunSummary runCampaignLocally(const Campaign& campaign, const std::string& out_dir,
                                   const LocalRunOptions& options) {
  const std::unique_ptr<DirectoryLock> lock = claimCampaignDirectory(campaign, out_dir);
  const int jobs = std::max(1, options.jobs);
  const double timeout_s = options.timeout_s > 0.0 ? options.timeout_s : campaign.timeout_s;

  LocalRunSummary summary;
  const RunSelection selection = selectRuns(campaign, out_dir, options.retry_failed);
  summary.already_done = selection.already_done;
  int finished = 0, failed = selection.failed;
  double finished_seconds = 0.0;  // wall time of the runs finished now
  std::deque<const CampaignRun*> pending(selection.to_run.begin(), selection.to_run.end());
  writeCampaignTable(campaign, out_dir);
  if (options.show_progress) {
    std::cout << "campaign " << campaign.name << ": " << campaign.runs.size() << " runs, "
              << summary.already_done << " already done, " << pending.size() << " to run on "
              << jobs << " worker" << (jobs > 1 ? "s" : "") << " -> " << out_dir << std::endl;
  }

  const StopSignals signals;
  const ProgressBar bar;
  const auto begin = Clock::now();
  const std::size_t to_run = pending.size();
  std::vector<ActiveRun> active;
  auto report = [&](const std::string& line) {
    if (!options.show_progress) return;
    bar.clear();
    std::cout << line << std::endl;
  };
  while (!pending.empty() || !active.empty()) {
    if (g_stop_signal != 0) {
      for (ActiveRun& a : active) a.child->signalGroup(SIGTERM);
      const auto asked = Clock::now();
      for (ActiveRun& a : active) {
        while (!a.child->poll() && secondsSince(asked) < 5.0) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        a.child->signalGroup(SIGKILL);
        a.child->wait();
      }
      summary.interrupted = true;
      bar.clear();
      std::cout << "campaign: stopped by signal " << g_stop_signal << "; " << active.size()
                << " unfinished run(s) will be redone when the campaign is started again"
                << std::endl;
      break;
    }
    while (static_cast<int>(active.size()) < jobs && !pending.empty()) {
      const CampaignRun* run = pending.front();
      pending.pop_front();
      const std::vector<std::string> command = prepareRun(out_dir, *run, options.kart_executable);
      ActiveRun a;
      a.run = run;
      a.start = Clock::now();
      a.child = std::make_unique<ChildProcess>(
          command, (fs::path(runDirectory(out_dir, *run)) / "log.txt").string());
      active.push_back(std::move(a));
      ++summary.ran;
    }
    for (auto it = active.begin(); it != active.end();) {
      const std::optional<ExitStatus> status = it->child->poll();
      const double elapsed = secondsSince(it->start);
      if (!status) {
        if (!it->timed_out && elapsed > timeout_s) {
          it->child->signalGroup(SIGTERM);
          it->timed_out = true;
          it->stop_sent = Clock::now();
        } else if (it->timed_out && secondsSince(it->stop_sent) > 5.0) {
          it->child->signalGroup(SIGKILL);
        }
        ++it;
        continue;
      }
      const CampaignRun& run = *it->run;
      const std::string log = (fs::path(runDirectory(out_dir, run)) / "log.txt").string();
      std::string outcome;
      if (it->timed_out) {
        outcome = "timed out after " + duration(timeout_s);
      } else if (!status->success()) {
        outcome = status->describe() + ": " + lastLogLine(log);
      } else if (readRunRecord(out_dir, run).state != RunRecord::State::kDone) {
        outcome = "ended without result.json: " + lastLogLine(log);
      }
      if (!outcome.empty()) {
        writeFailedRun(out_dir, run, outcome, elapsed);
        ++failed;
      }
      ++finished;
      finished_seconds += elapsed;
      report("campaign: run " + run.label() +
             (outcome.empty() ? ": done" : ": FAILED, " + outcome) + " (" + duration(elapsed) +
             ", " + std::to_string(finished) + "/" + std::to_string(to_run) + ")");
      writeCampaignTable(campaign, out_dir);
      it = active.erase(it);
    }
    if (bar.enabled()) {
      std::ostringstream text;
      text << finished << "/" << to_run << " runs, " << active.size() << " running, " << failed
           << " failed, " << duration(secondsSince(begin)) << " elapsed";
      if (finished > 0) {
        const double mean = finished_seconds / finished;
        const double left = static_cast<double>(pending.size() + active.size()) * mean / jobs;
        text << ", ~" << duration(left) << " left";
      }
      bar.show(to_run > 0 ? finished / static_cast<double>(to_run) : 1.0, text.str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  bar.clear();
  summary.failed = failed;
  writeCampaignTable(campaign, out_dir);
  return summary;
}

}  // namespace kart::experiments
