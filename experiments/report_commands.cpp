// `kart report`: figures and tables of race runs, drawn by experiments/report/report.py
// with matplotlib into the report's temporary directory, which is put in place only if the
// script succeeds: a report is whole or absent.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/child_process.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/commands.h"

namespace kart::cli {
namespace {

struct ReportOptions {
  std::vector<std::string> runs, labels;
  std::vector<double> corner;
  std::string out, model, data;
};

/// The report script: $KART_REPORT_SCRIPT, else the source tree's.
std::string reportScript() {
  if (const char* path = std::getenv("KART_REPORT_SCRIPT")) return path;
  return KART_REPORT_SCRIPT;
}

void runReport(const ReportOptions& o) {
  const std::string script = reportScript();
  if (!std::filesystem::exists(script)) {
    throw InputError(script, 0, "", "the report script is missing (set KART_REPORT_SCRIPT)");
  }
  if (!o.corner.empty() && o.corner.size() != 2) {
    throw InputError("--corner", 0, "", "give two arc lengths, S0 S1");
  }
  OutputDirectory out(o.out, OutputKind::kReport);
  std::vector<std::string> args = {figurePython(), script, "--out", out.path(), "--runs"};
  args.insert(args.end(), o.runs.begin(), o.runs.end());
  if (!o.labels.empty()) {
    args.emplace_back("--labels");
    args.insert(args.end(), o.labels.begin(), o.labels.end());
  }
  if (!o.corner.empty()) {
    args.insert(args.end(), {"--corner", std::to_string(o.corner[0]), std::to_string(o.corner[1])});
  }
  if (!o.model.empty()) args.insert(args.end(), {"--model", o.model});
  if (!o.data.empty()) args.insert(args.end(), {"--data", o.data});
  args.insert(args.end(), {"--kart-exe", std::filesystem::read_symlink("/proc/self/exe").string()});
  args.insert(args.end(), {"--shown-out", o.out});
  ChildProcess child(args, "");
  const ExitStatus status = child.waitInterruptibly();
  if (status.code == 127) {
    throw InputError(args[0], 0, "", "cannot run Python (apt-get install python3-matplotlib)");
  }
  if (!status.success()) throw ExitCode{status.signal != 0 ? 1 : status.code};  // it said why
  out.commit();
}

}  // namespace

std::string figurePython() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

void registerReportCommands(CLI::App& app) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* command = app.add_subcommand(
      "report", "figures (PNG) and tables (Markdown, CSV) of race runs, and of a GP fit");
  command->add_option("--runs", options->runs, "race run directories (kart race --out)")
      ->required();
  command->add_option("--out", options->out, "output directory")->required();
  command->add_option("--labels", options->labels, "one legend label per run");
  command->add_option("--corner", options->corner, "S0 S1: the corner of the e_y figure [m]")
      ->expected(2);
  command->add_option("--model", options->model, "GP model file: draw its fit on --data");
  command->add_option("--data", options->data, "data set (kart collect) for the GP fit");
  command->callback([options]() { runReport(*options); });
}

}  // namespace kart::cli
