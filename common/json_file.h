#pragma once
// Reading JSON files the project writes (model files, run summaries) with errors that name
// the file and the dotted field path, e.g. "summary.json: solve_ms.p99: must be a number".

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace kart {

/// Parses the JSON file at `path`. Throws InputError if it cannot be opened or parsed.
nlohmann::json readJsonFile(const std::string& path);

/// Reads fields of a JSON document, naming the file and the field path in errors.
class JsonFieldReader {
 public:
  explicit JsonFieldReader(std::string source) : source_(std::move(source)) {}

  /// Throws InputError(source, 0, field, reason).
  [[noreturn]] void fail(const std::string& field, const std::string& reason) const;
  /// node[key], which must exist; `path` is node's own field path ("" for the root).
  const nlohmann::json& member(const nlohmann::json& node, const std::string& key,
                               const std::string& path) const;
  /// A finite number (and > 0 if `positive`).
  double number(const nlohmann::json& value, const std::string& field, bool positive) const;
  /// A string.
  std::string text(const nlohmann::json& value, const std::string& field) const;
  /// An array of finite numbers, of `size` entries unless size < 0.
  Eigen::VectorXd vector(const nlohmann::json& value, const std::string& field, Eigen::Index size,
                         bool positive) const;
  /// "path.key", or "key" for the root.
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string source_;
};

}  // namespace kart
