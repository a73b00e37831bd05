// `kart compare`: race summaries side by side, with the paper's numbers.

#include <filesystem>
#include <iostream>
#include <memory>

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "common/output_directory.h"
#include "experiments/commands.h"
#include "experiments/compare.h"

namespace kart::cli {
namespace {

struct CompareOptions {
  std::vector<std::string> runs;
  std::string out;
};

void runCompare(const CompareOptions& options) {
  std::filesystem::path json = options.out;
  json.replace_extension(".json");
  if (!options.out.empty()) {
    if (json == std::filesystem::path(options.out)) {
      throw InputError("--out", 0, "", "must not end in .json (the JSON goes beside it)");
    }
    checkOutputFile(options.out, "--out");
    checkOutputFile(json, "--out");
  }
  std::vector<experiments::RunSummary> runs;
  for (const std::string& run : options.runs) runs.push_back(experiments::loadRunSummary(run));
  const std::string markdown = experiments::comparisonMarkdown(runs);
  std::cout << markdown;
  if (options.out.empty()) return;
  if (json.has_parent_path()) std::filesystem::create_directories(json.parent_path());
  // Both complete before either takes its name: the pair is replaced as one, but for the
  // instant between two renames.
  PendingFile markdown_file(options.out);
  PendingFile json_file(json.string());
  markdown_file.write([&](std::ostream& file) { file << markdown; });
  json_file.write(
      [&](std::ostream& file) { file << experiments::comparisonJson(runs).dump(2) << '\n'; });
  json_file.commit();
  markdown_file.commit();
}

}  // namespace

void registerCompareCommands(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* command = app.add_subcommand(
      "compare",
      "race runs side by side (lap times, violation, one-step RMSE, solve times) "
      "with the paper's numbers");
  command
      ->add_option("--runs", options->runs, "race output directories (the first is the baseline)")
      ->required()
      ->expected(1, -1);
  command->add_option("--out", options->out, "also write this Markdown file and its .json twin");
  command->callback([options]() { runCompare(*options); });
}

}  // namespace kart::cli
