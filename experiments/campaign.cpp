#include "experiments/campaign.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "common/atomic_file.h"
#include "common/config.h"
#include "common/input_error.h"
#include "common/json_file.h"
#include "common/output_directory.h"
#include "experiments/compare.h"
#include "experiments/experiment.h"
#include "models/gp_model_file.h"

namespace kart::experiments {
namespace {

namespace fs = std::filesystem;

/// One setting of a case or of the sweep: a dotted key, its value, where it was written.
struct Setting {
  std::string key;
  YAML::Node value;
  int line = 0;
};

int lineOf(const YAML::Node& node) { return node.Mark().line + 1; }

std::string yamlText(const YAML::Node& value) {
  if (value.IsScalar()) return value.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << value;
  return out.c_str();
}

std::vector<std::string> splitKey(const Setting& s, const std::string& source) {
  std::vector<std::string> parts;
  std::stringstream in(s.key);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  if (parts.empty() || s.key.back() == '.' ||
      std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    throw InputError(source, s.line, s.key, "not a dotted key such as race.gp.mode");
  }
  return parts;
}

/// Sets node.parts[i].parts[i+1]... = value, making mappings on the way.
void setPath(YAML::Node node, const std::vector<std::string>& parts, std::size_t i,
             const Setting& s, const std::string& source) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = YAML::Clone(s.value);
    return;
  }
  const YAML::Node child = node[parts[i]];
  if (!child.IsDefined() || child.IsNull()) {
    node[parts[i]] = YAML::Node(YAML::NodeType::Map);
  } else if (!child.IsMap()) {
    throw InputError(source, s.line, s.key, parts[i] + " is a value, not a section");
  }
  setPath(node[parts[i]], parts, i + 1, s, source);
}

bool startsWith(const std::string& text, const std::string& prefix) {
  return text.size() >= prefix.size() && text.compare(0, prefix.size(), prefix) == 0;
}

/// The error of one run's experiment, placed at the setting it concerns if any.
[[noreturn]] void rethrowForRun(const InputError& e, const std::vector<Setting>& settings,
                                const CampaignRun& run) {
  for (const Setting& s : settings) {
    const std::string& field = e.field();
    if (!field.empty() &&
        (field == s.key || startsWith(field, s.key + ".") || startsWith(s.key, field + "."))) {
      throw InputError(e.source(), s.line, field, e.reason() + " (run " + run.label() + ")");
    }
  }
  throw InputError(e.source(), e.line(), e.field(), e.reason() + " (run " + run.label() + ")");
}

std::string absolutePath(const std::string& path) {
  return path.empty() ? path : fs::absolute(path).lexically_normal().string();
}

/// Loads each file a run names once, so that a bad path is found before anything runs.
class FileChecker {
 public:
  void check(const ExperimentConfig& c) {
    if (tracks_.insert(c.track + (c.allow_self_crossing ? "|x" : "")).second) {
      TrackLoadOptions options;
      options.allow_self_crossing = c.allow_self_crossing;
      loadTrack(c.track, options);
    }
    if (!c.kart.empty() && karts_.insert(c.kart).second) loadKartParams(c.kart);
    if (c.collect_laps == 0 && c.race.controller == ControllerKind::kGp &&
        models_.insert(c.race.gp_model).second) {
      loadGpModel(c.race.gp_model);
    }
  }

 private:
  std::set<std::string> tracks_, karts_, models_;
};

std::vector<Setting> readSettings(const YAML::Node& map, const std::set<std::string>& reserved,
                                  const std::string& source) {
  std::vector<Setting> settings;
  for (const auto& entry : map) {
    const std::string key = yamlKey(entry.first, source, "cases");
    if (reserved.count(key) == 0) settings.push_back({key, entry.second, lineOf(entry.first)});
  }
  return settings;
}

}  // namespace

std::string CampaignRun::label() const {
  std::string detail = name;
  for (const auto& [setting, value] : settings) {
    if (!detail.empty()) detail += ", ";
    detail += setting;
    detail += '=';
    detail += value;
  }
  return detail.empty() ? id : id + ": " + detail;
}

Campaign loadCampaign(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap()) throw InputError(path, lineOf(root), "", "expected a mapping");
  const std::set<std::string> known = {"name", "description", "timeout_s", "jobs",
                                       "base", "sweep",       "cases",     "slurm"};
  for (const auto& entry : root) {
    const std::string key = yamlKey(entry.first, path, "");
    if (known.count(key) == 0) {
      throw InputError(path, lineOf(entry.first), key,
                       "unknown key (known here: base, cases, description, jobs, name, slurm, "
                       "sweep, timeout_s)");
    }
  }
  Campaign campaign;
  campaign.source = path;
  campaign.name = fs::path(path).stem().string();
  try {
    if (root["name"]) campaign.name = root["name"].as<std::string>();
    if (root["timeout_s"]) campaign.timeout_s = root["timeout_s"].as<double>();
    if (root["jobs"]) campaign.jobs = root["jobs"].as<int>();
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "",
                     "expected name: text, timeout_s: number, jobs: integer");
  }
  if (!kCampaignTimeoutRange.contains(campaign.timeout_s)) {
    throw InputError(path, lineOf(root["timeout_s"]), "timeout_s",
                     kCampaignTimeoutRange.refusal(campaign.timeout_s));
  }
  if (!kCampaignJobsRange.contains(campaign.jobs)) {
    throw InputError(path, lineOf(root["jobs"]), "jobs", kCampaignJobsRange.refusal(campaign.jobs));
  }
  if (const YAML::Node slurm = root["slurm"]; slurm && !slurm.IsNull()) {
    try {
      readConfig(slurm, path, campaign.slurm);
    } catch (const InputError& e) {
      throw InputError(e.source(), e.line(), "slurm." + e.field(), e.reason());
    }
    validateSlurmSettings(campaign.slurm, path, lineOf(slurm));
  }

  YAML::Node base(YAML::NodeType::Map);
  if (const YAML::Node given = root["base"]; given && !given.IsNull()) {
    if (!given.IsMap()) throw InputError(path, lineOf(given), "base", "expected a mapping");
    ExperimentConfig check;  // the base's own errors, with their lines
    readConfig(given, path, check);
    base = YAML::Clone(given);
  }

  // The cases (one empty case without any), then the sweep's lists.
  std::vector<std::pair<std::string, std::vector<Setting>>> cases;
  if (const YAML::Node list = root["cases"]) {
    if (!list.IsSequence() || list.size() == 0) {
      throw InputError(path, lineOf(list), "cases", "expected a non-empty list of mappings");
    }
    campaign.has_cases = true;
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node item = list[i];
      if (!item.IsMap()) {
        throw InputError(path, lineOf(item), "cases[" + std::to_string(i) + "]",
                         "expected a mapping of settings");
      }
      std::string name = "case" + std::to_string(i);
      if (item["name"]) {
        if (!item["name"].IsScalar()) {
          throw InputError(path, lineOf(item["name"]), "name", "expected text");
        }
        name = item["name"].Scalar();
      }
      if (!names.insert(name).second) {
        throw InputError(path, lineOf(item), "cases[" + std::to_string(i) + "].name",
                         "'" + name + "' names two cases");
      }
      cases.emplace_back(name, readSettings(item, {"name"}, path));
    }
  } else {
    cases.emplace_back("", std::vector<Setting>{});
  }
  std::vector<Setting> sweep_keys;
  std::vector<std::vector<YAML::Node>> sweep_values;
  if (const YAML::Node sweep = root["sweep"]) {
    if (!sweep.IsMap()) {
      throw InputError(path, lineOf(sweep), "sweep", "expected a mapping of lists");
    }
    for (const auto& entry : sweep) {
      const Setting key{yamlKey(entry.first, path, "sweep"), {}, lineOf(entry.first)};
      if (!entry.second.IsSequence() || entry.second.size() == 0) {
        throw InputError(path, key.line, "sweep." + key.key, "expected a non-empty list of values");
      }
      sweep_keys.push_back(key);
      std::vector<YAML::Node> values;
      for (const YAML::Node& v : entry.second) values.push_back(v);
      sweep_values.push_back(values);
    }
  }
  auto add_swept = [&](const std::string& key) {
    if (std::find(campaign.swept_keys.begin(), campaign.swept_keys.end(), key) ==
        campaign.swept_keys.end()) {
      campaign.swept_keys.push_back(key);
    }
  };
  for (const auto& [name, settings] : cases) {
    for (const Setting& s : settings) add_swept(s.key);
  }
  for (const Setting& s : sweep_keys) {
    add_swept(s.key);
    campaign.sweep_keys.push_back(s.key);
  }

  std::size_t combinations = 1;
  for (std::size_t k = 0; k < sweep_values.size(); ++k) {
    combinations *= sweep_values[k].size();
    if (cases.size() * combinations > kMaxCampaignRuns) {
      throw InputError(path, sweep_keys[k].line, "sweep." + sweep_keys[k].key,
                       "makes more than " + std::to_string(kMaxCampaignRuns) + " runs");
    }
  }
  const std::size_t total = cases.size() * combinations;
  const int digits = std::max<int>(3, static_cast<int>(std::to_string(total - 1).size()));
  FileChecker files;
  FileKeyCache file_keys;
  for (const auto& [name, case_settings] : cases) {
    for (std::size_t c = 0; c < combinations; ++c) {
      // The sweep's pick for this combination: the last key changes fastest.
      std::vector<std::size_t> picks(sweep_keys.size());
      std::size_t rest = c;
      for (std::size_t k = sweep_keys.size(); k-- > 0;) {
        picks[k] = rest % sweep_values[k].size();
        rest /= sweep_values[k].size();
      }
      // (Settings are only ever constructed, never assigned: assigning a YAML::Node writes
      // through to the node it refers to.)
      std::vector<Setting> settings = case_settings;
      for (std::size_t k = 0; k < sweep_keys.size(); ++k) {
        for (const Setting& s : case_settings) {
          if (s.key == sweep_keys[k].key) {
            throw InputError(path, sweep_keys[k].line, s.key,
                             "set by both case '" + name + "' and the sweep");
          }
        }
        settings.push_back(
            Setting{sweep_keys[k].key, sweep_values[k][picks[k]], sweep_keys[k].line});
      }
      CampaignRun run;
      std::ostringstream id;
      id << std::setw(digits) << std::setfill('0') << campaign.runs.size();
      run.id = id.str();
      run.name = name;
      for (const Setting& s : settings) run.settings.emplace_back(s.key, yamlText(s.value));

      YAML::Node node = YAML::Clone(base);
      for (const Setting& s : settings) setPath(node, splitKey(s, path), 0, s, path);
      ExperimentConfig config;
      try {
        readConfig(node, path, config);
        validateExperimentConfig(config, path);
      } catch (const InputError& e) {
        rethrowForRun(e, settings, run);
      }
      config.track = absolutePath(config.track);
      config.kart = absolutePath(config.kart);
      config.race.gp_model = absolutePath(config.race.gp_model);
      files.check(config);
      run.spec = configToYaml(config);
      run.key = experimentKey(config, &file_keys);
      campaign.runs.push_back(std::move(run));
    }
  }
  return campaign;
}

void validateSlurmSettings(const SlurmSettings& slurm, const std::string& source, int line) {
  try {
    checkRanges(slurm, source);
  } catch (const InputError& e) {
    throw InputError(source, line, "slurm." + e.field(), e.reason());
  }
  for (const std::string& option : slurm.sbatch_options) {
    if (option.rfind("--", 0) != 0 || option.find('\n') != std::string::npos) {
      throw InputError(source, line, "slurm.sbatch_options",
                       "'" + option + "' is not one sbatch option such as --account=kart");
    }
  }
}

RunSelection selectRuns(const Campaign& campaign, const std::string& out_dir, bool retry_failed) {
  RunSelection selection;
  for (const CampaignRun& run : campaign.runs) {
    const RunRecord record = readRunRecord(out_dir, run);
    if (record.state == RunRecord::State::kDone ||
        (record.state == RunRecord::State::kFailed && !retry_failed)) {
      ++selection.already_done;
      selection.failed += record.state == RunRecord::State::kFailed ? 1 : 0;
    } else {
      selection.to_run.push_back(&run);
    }
  }
  return selection;
}

void prepareCampaignDirectory(const Campaign& campaign, const std::string& out_dir) {
  std::error_code error;
  fs::create_directories(fs::path(out_dir) / "runs", error);
  if (error) throw InputError(out_dir, 0, "", "cannot create the directory: " + error.message());
  std::ifstream source(campaign.source);
  std::stringstream text;
  text << source.rdbuf();
  writeFileAtomically((fs::path(out_dir) / "campaign.yaml").string(),
                      [&](std::ostream& out) { out << text.str(); });
  const nlohmann::json where = {{"config", absolutePath(campaign.source)},
                                {"working_directory", fs::current_path().string()}};
  writeFileAtomically((fs::path(out_dir) / "campaign.json").string(),
                      [&](std::ostream& out) { out << where.dump(2) << '\n'; });
}

Campaign loadCampaignOf(const std::string& out_dir) {
  const std::string path = (fs::path(out_dir) / "campaign.json").string();
  const nlohmann::json where = readJsonFile(path);
  if (!where.contains("config") || !where["config"].is_string() ||
      !where.contains("working_directory") || !where["working_directory"].is_string()) {
    throw InputError(path, 0, "config", "not a campaign directory's record");
  }
  // Relative paths in the config are the working directory's, as when it was planned.
  const fs::path before = fs::current_path();
  std::error_code error;
  fs::current_path(where["working_directory"].get<std::string>(), error);
  if (error) {
    throw InputError(path, 0, "working_directory", "cannot enter it: " + error.message());
  }
  try {
    Campaign campaign = loadCampaign(where["config"].get<std::string>());
    fs::current_path(before);
    return campaign;
  } catch (...) {
    fs::current_path(before);
    throw;
  }
}

std::vector<std::string> prepareRun(const std::string& out_dir, const CampaignRun& run,
                                    const std::string& kart_executable) {
  const fs::path dir(runDirectory(out_dir, run));
  const std::string spec_path = (dir / "run.yaml").string();
  std::error_code error;
  if (fs::exists(dir, error)) {
    if (outputKindOf(dir) != OutputKind::kExperiment) {
      throw InputError(dir.string(), 0, "",
                       "holds files that no kart campaign wrote: move them out of the campaign");
    }
    // The same spec: the experiment resumes the steps it finished; another: a new run.
    std::ifstream recorded(spec_path);
    std::stringstream text;
    text << recorded.rdbuf();
    if (text.str() != run.spec) removeOutputTree(dir);
  }
  fs::create_directories(dir);
  writeOutputMarker(dir, OutputKind::kExperiment);
  writeFileAtomically(spec_path, [&](std::ostream& out) { out << run.spec; });
  return {kart_executable, "experiment", "--config", spec_path, "--out", dir.string()};
}

std::string lastLogLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  const std::size_t cut = last.rfind('\r');  // a progress bar's last redraw
  return cut == std::string::npos ? last : last.substr(cut + 1);
}

std::string runDirectory(const std::string& out_dir, const CampaignRun& run) {
  return (fs::path(out_dir) / "runs" / run.id).string();
}

RunRecord readRunRecord(const std::string& out_dir, const CampaignRun& run) {
  RunRecord record;
  const fs::path dir(runDirectory(out_dir, run));
  std::ifstream spec_file(dir / "run.yaml");
  if (!spec_file) return record;
  std::stringstream spec;
  spec << spec_file.rdbuf();
  if (spec.str() != run.spec) return record;
  std::ifstream result_file(dir / "result.json");
  if (!result_file) return record;
  const nlohmann::json result = nlohmann::json::parse(result_file, nullptr, false);
  if (!result.is_object() || !result.contains("status")) return record;
  if (result.contains("wall_time_s") && result["wall_time_s"].is_number()) {
    record.wall_time_s = result["wall_time_s"].get<double>();
  }
  if (result["status"] == "ok") {
    // Done only with the key of the run's inputs as they are now (an edited track is not).
    if (!result.contains("key") || result["key"] != run.key) return record;
    record.state = RunRecord::State::kDone;
  } else if (result["status"] == "failed") {
    record.state = RunRecord::State::kFailed;
    if (result.contains("reason") && result["reason"].is_string()) {
      record.reason = result["reason"].get<std::string>();
    }
  }
  return record;
}

void writeFailedRun(const std::string& out_dir, const CampaignRun& run, const std::string& reason,
                    double wall_time_s) {
  writeFileAtomically((fs::path(runDirectory(out_dir, run)) / "result.json").string(),
                      [&](std::ostream& file) {
                        file << nlohmann::json{{"status", "failed"},
                                               {"reason", reason},
                                               {"wall_time_s", wall_time_s}}
                                    .dump(2)
                             << '\n';
                      });
}

namespace {

/// One row of the campaign table: column name, value as text.
using TableRow = std::vector<std::pair<std::string, std::string>>;

std::string number(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

TableRow tableRow(const Campaign& campaign, const std::string& out_dir, const CampaignRun& run) {
  TableRow row = {{"run", run.id}};
  if (campaign.has_cases) row.emplace_back("name", run.name);
  for (const std::string& key : campaign.swept_keys) {
    std::string value;
    for (const auto& [k, v] : run.settings) {
      if (k == key) value = v;
    }
    row.emplace_back(key, value);
  }
  const RunRecord record = readRunRecord(out_dir, run);
  const char* status = record.state == RunRecord::State::kDone     ? "ok"
                       : record.state == RunRecord::State::kFailed ? "failed"
                                                                   : "pending";
  row.emplace_back("status", status);
  const std::vector<std::string> metrics = {
      "laps_completed",       "crashed",         "lap_times_s",       "flying_lap_mean_s",
      "best_lap_s",           "max_violation_m", "rmse_vy",           "rmse_yaw_rate",
      "solve_ms_mean",        "solve_ms_p99",    "solve_ms_max",      "gp_nn_rmse_dvy",
      "gp_nn_rmse_dyaw_rate", "coverage",        "lap_ratio_nominal", "lap_ratio_informed",
      "wall_time_s",          "reason"};
  std::map<std::string, std::string> m;
  if (record.state == RunRecord::State::kDone) {
    const RunSummary s = loadRunSummary((fs::path(runDirectory(out_dir, run)) / "race").string());
    m["laps_completed"] =
        std::to_string(s.lap_times_s.size()) + "/" + std::to_string(s.laps_requested);
    m["crashed"] = s.crashed ? "yes" : "no";
    for (const double lap : s.lap_times_s) {
      m["lap_times_s"] += (m["lap_times_s"].empty() ? "" : " ") + number(lap, 2);
    }
    if (!s.lap_times_s.empty()) {
      m["flying_lap_mean_s"] = number(s.flyingLapMean(), 3);
      m["best_lap_s"] = number(*std::min_element(s.lap_times_s.begin(), s.lap_times_s.end()), 2);
    }
    m["max_violation_m"] = number(s.max_track_violation_m, 3);
    m["rmse_vy"] = number(s.one_step_rmse_vy, 4);
    m["rmse_yaw_rate"] = number(s.one_step_rmse_yaw_rate, 4);
    m["solve_ms_mean"] = number(s.solve_ms_mean, 2);
    m["solve_ms_p99"] = number(s.solve_ms_p99, 2);
    m["solve_ms_max"] = number(s.solve_ms_max, 2);
    if (s.controller == "gp") m["coverage"] = number(s.coverage, 3);
    // A learning run's references: the nominal and the informed NMPC on the same plant.
    const fs::path references = fs::path(runDirectory(out_dir, run)) / "learning" / "references";
    for (const auto& [kind, key] :
         {std::pair{"nominal", "lap_ratio_nominal"}, std::pair{"informed", "lap_ratio_informed"}}) {
      if (!fs::exists(references / kind / "summary.json") || s.lap_times_s.empty()) continue;
      const double reference = loadRunSummary((references / kind).string()).flyingLapMean();
      if (reference > 0.0) m[key] = number(s.flyingLapMean() / reference, 3);
    }
    const fs::path train = fs::path(runDirectory(out_dir, run)) / "gp" / "train_report.json";
    if (fs::exists(train)) {
      const nlohmann::json report = readJsonFile(train.string());
      const JsonFieldReader r(train.string());
      const nlohmann::json& nn = r.member(r.member(report, "rmse", ""), "nn", "rmse");
      m["gp_nn_rmse_dvy"] =
          number(r.number(r.member(nn, "dvy", "rmse.nn"), "rmse.nn.dvy", false), 3);
      m["gp_nn_rmse_dyaw_rate"] =
          number(r.number(r.member(nn, "dyaw_rate", "rmse.nn"), "rmse.nn.dyaw_rate", false), 3);
    }
  }
  if (record.state != RunRecord::State::kPending) m["wall_time_s"] = number(record.wall_time_s, 1);
  m["reason"] = record.reason;
  for (const std::string& key : metrics) row.emplace_back(key, m[key]);
  return row;
}

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string markdownField(const std::string& text) {
  std::string escaped;
  for (const char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
  return escaped.empty() ? "-" : escaped;
}

}  // namespace

bool writeCampaignTable(const Campaign& campaign, const std::string& out_dir,
                        const CampaignFigures& figures) {
  std::vector<TableRow> rows;
  for (const CampaignRun& run : campaign.runs) rows.push_back(tableRow(campaign, out_dir, run));
  ResultSet result(out_dir, OutputKind::kCampaign);
  const fs::path into(result.path());
  writeFileAtomically((into / "table.csv").string(), [&](std::ostream& out) {
    for (std::size_t c = 0; c < rows.front().size(); ++c) {
      out << (c ? "," : "") << csvField(rows.front()[c].first);
    }
    out << '\n';
    for (const TableRow& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << csvField(row[c].second);
      out << '\n';
    }
  });
  writeFileAtomically((into / "table.md").string(), [&](std::ostream& out) {
    out << "# Campaign " << campaign.name << "\n\n"
        << campaign.runs.size() << " runs of " << campaign.source << ".\n\n|";
    for (const auto& [name, value] : rows.front()) out << ' ' << markdownField(name) << " |";
    out << "\n|";
    for (std::size_t c = 0; c < rows.front().size(); ++c) out << "---|";
    out << '\n';
    for (const TableRow& row : rows) {
      out << '|';
      for (const auto& [name, value] : row) out << ' ' << markdownField(value) << " |";
      out << '\n';
    }
  });
  bool figures_ok = true;
  if (figures) {
    figures_ok = figures(result.path());
    if (!figures_ok) removeOutputTree(into / "figures");
  }
  result.commit();
  return figures_ok;
}

}  // namespace kart::experiments
