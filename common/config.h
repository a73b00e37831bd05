#pragma once
// Configs are plain structs with commented defaults. Each struct lists its fields once, in a
// member template `visit`, and that one list serves both reading YAML (unknown keys refused
// by name, values checked, errors as file:line: key: reason) and writing it with comments:
//
//   struct SteeringParams {
//     double rate_limit = 2.0;  // column rate limit [rad/s]
//     template <class Visitor> void visit(Visitor& v) {
//       v("rate_limit", rate_limit, "column rate limit [rad/s]");
//     }
//   };
//
// Supported field types: double, int, bool, std::string, std::vector of any of these, an
// enum with names (common/enum_names.h; its word), any struct with its own `visit` (a nested
// mapping) and std::vector of such structs (a list of mappings). A key absent from the YAML keeps
// its default.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "common/enum_names.h"
#include "common/input_error.h"

namespace kart {

/// The text of a mapping's key `key` (in the mapping at `path` of `source`); InputError for
/// a key that is a mapping or a list (`{a: 1}: 2`, `? [1, 2]`), which no config has.
inline std::string yamlKey(const YAML::Node& key, const std::string& source,
                           const std::string& path) {
  if (!key.IsScalar()) {
    throw InputError(source, key.Mark().line + 1, path,
                     "a key must be a word, not a mapping or a list");
  }
  return key.Scalar();
}

namespace config_detail {

/// Reads one YAML mapping into a visitable struct, remembering which keys it used.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string source, std::string path)
      : node_(node), source_(std::move(source)), path_(std::move(path)) {}

  template <typename T>
  void operator()(const char* key, T& field, const char* /*doc*/) {
    used_.insert(key);
    const YAML::Node value = node_[key];
    if (!value) return;
    read(value, qualified(key), field);
  }

  /// Refuses any key of the mapping that no field used.
  void rejectUnknownKeys() const {
    for (const auto& entry : node_) {
      const std::string key = yamlKey(entry.first, source_, path_);
      if (used_.count(key) == 0) {
        std::string known;
        for (const auto& k : used_) known += (known.empty() ? "" : ", ") + k;
        throw InputError(source_, entry.first.Mark().line + 1, qualified(key.c_str()),
                         "unknown key (known here: " + known + ")");
      }
    }
  }

 private:
  std::string qualified(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void fail(const YAML::Node& value, const std::string& key,
                         const std::string& reason) const {
    throw InputError(source_, value.Mark().line + 1, key, reason);
  }

  template <typename Scalar>
  Scalar scalar(const YAML::Node& value, const std::string& key, const char* what) const {
    if (!value.IsScalar()) fail(value, key, std::string("expected ") + what);
    try {
      return value.as<Scalar>();
    } catch (const YAML::Exception&) {
      fail(value, key, std::string("expected ") + what + ", found '" + value.Scalar() + "'");
    }
  }

  void read(const YAML::Node& value, const std::string& key, double& field) const {
    field = scalar<double>(value, key, "a number");
    if (!std::isfinite(field)) fail(value, key, "expected a finite number");
  }
  void read(const YAML::Node& value, const std::string& key, int& field) const {
    field = scalar<int>(value, key, "an integer");
  }
  void read(const YAML::Node& value, const std::string& key, bool& field) const {
    field = scalar<bool>(value, key, "true or false");
  }
  void read(const YAML::Node& value, const std::string& key, std::string& field) const {
    field = scalar<std::string>(value, key, "a string");
  }
  template <NamedEnum E>
  void read(const YAML::Node& value, const std::string& key, E& field) const {
    const std::string word = scalar<std::string>(value, key, "a word");
    const std::optional<E> parsed = parseEnum<E>(word);
    if (!parsed) fail(value, key, "must be " + enumNameList<E>() + ", not '" + word + "'");
    field = *parsed;
  }
  template <typename T>
  void read(const YAML::Node& value, const std::string& key, std::vector<T>& field) const {
    if (!value.IsSequence()) {
      if constexpr (std::is_same_v<T, std::string>) {
        fail(value, key, "expected a list of strings");
      } else if constexpr (std::is_arithmetic_v<T>) {
        fail(value, key, "expected a list of numbers");
      } else {
        fail(value, key, "expected a list of mappings");
      }
    }
    field.clear();
    for (std::size_t i = 0; i < value.size(); ++i) {
      T element{};
      read(value[i], key + "[" + std::to_string(i) + "]", element);
      field.push_back(element);
    }
  }
  template <typename T>
  requires requires(T t, YamlReader r) { t.visit(r); }
  void read(const YAML::Node& value, const std::string& key, T& field) const {
    if (!value.IsMap()) fail(value, key, "expected a mapping");
    YamlReader nested(value, source_, key);
    field.visit(nested);
    nested.rejectUnknownKeys();
  }

  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::set<std::string> used_;
};

/// Writes a visitable struct as a YAML mapping, with each field's doc as a comment.
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}

  template <typename T>
  void operator()(const char* key, const T& field, const char* doc) {
    out_ << YAML::Key << key << YAML::Value;
    write(field);
    if (doc != nullptr && *doc != '\0') out_ << YAML::Comment(doc);
  }

 private:
  void write(double value) { out_ << value; }
  void write(int value) { out_ << value; }
  void write(bool value) { out_ << value; }
  void write(const std::string& value) { out_ << value; }
  template <NamedEnum E>
  void write(const E& value) {
    out_ << std::string(enumName(value));
  }
  template <typename T>
  void write(const std::vector<T>& value) {
    if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
      out_ << YAML::Flow << value;
    } else {  // mappings, one per element
      out_ << YAML::BeginSeq;
      for (const T& element : value) write(element);
      out_ << YAML::EndSeq;
    }
  }
  template <typename T>
  void write(const T& value) {
    T copy = value;  // visit() is not const: it also serves the reader
    out_ << YAML::BeginMap;
    copy.visit(*this);
    out_ << YAML::EndMap;
  }

  YAML::Emitter& out_;
};

}  // namespace config_detail

/// Reads `config` from the YAML mapping `node` (fields absent keep their defaults). `source`
/// names the file in errors. Throws InputError for unknown keys and bad values.
template <typename Config>
void readConfig(const YAML::Node& node, const std::string& source, Config& config) {
  if (!node.IsMap()) throw InputError(source, node.Mark().line + 1, "", "expected a mapping");
  config_detail::YamlReader reader(node, source, "");
  config.visit(reader);
  reader.rejectUnknownKeys();
}

/// Parses YAML text and reads `config` from it.
template <typename Config>
void readConfigText(const std::string& text, const std::string& source, Config& config) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  readConfig(node, source, config);
}

/// Parses the YAML file at `path`. Throws InputError if it cannot be opened or parsed.
inline YAML::Node loadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "", "cannot open file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
}

/// Loads a YAML file into `config`; throws InputError if it cannot be read.
template <typename Config>
void loadConfigFile(const std::string& path, Config& config) {
  readConfig(loadYamlFile(path), path, config);
}

/// The config as commented YAML text.
template <typename Config>
std::string configToYaml(const Config& config) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  config_detail::YamlWriter writer(out);
  Config copy = config;
  copy.visit(writer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace kart
