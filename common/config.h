#pragma once
// Configs are plain structs with commented defaults. Each struct lists its fields once, in a
// member template `visit`, and that one list serves both reading YAML (unknown keys refused
// by name, values checked, errors as file:line: key: reason) and writing it with comments:
//
//   struct SteeringParams {
//     double rate_limit = 2.0;  // column rate limit [rad/s]
//     template <class Visitor> void visit(Visitor& v) {
//       v("rate_limit", rate_limit, "column rate limit [rad/s]", Range::above(0, 100));
//     }
//   };
//
// A numeric field (or a list of numbers) may declare its valid values, a Range
// (common/range.h): the reader refuses a value outside with its line, checkRanges() refuses
// one in a config built in code, and the writer prints the range beside the doc.
//
// Supported field types: double, int, bool, std::string, std::vector of any of these, an
// enum with names (common/enum_names.h; its word), any struct with its own `visit` (a nested
// mapping) and std::vector of such structs (a list of mappings). A key absent from the YAML keeps
// its default.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "common/enum_names.h"
#include "common/input_error.h"
#include "common/range.h"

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
  void operator()(const char* key, T& field, const char* /*doc*/,
                  std::optional<Range> range = std::nullopt) {
    used_.insert(key);
    const YAML::Node value = node_[key];
    if (!value) return;
    read(value, qualified(key), field);
    if constexpr (std::is_arithmetic_v<T>) {
      if (range && !range->contains(static_cast<double>(field))) {
        fail(value, qualified(key), range->refusal(field));
      }
    } else if constexpr (requires { requires std::is_arithmetic_v<typename T::value_type>; }) {
      for (std::size_t i = 0; range && i < field.size(); ++i) {
        if (!range->contains(static_cast<double>(field[i]))) {
          fail(value[i], qualified(key) + "[" + std::to_string(i) + "]", range->refusal(field[i]));
        }
      }
    }
  }

  /// Refuses any key of the mapping that no field used, and a key given twice (YAML keeps
  /// one of them silently).
  void rejectUnknownKeys() const {
    std::map<std::string, int> lines;  // key -> the line it was first given on
    for (const auto& entry : node_) {
      const std::string key = yamlKey(entry.first, source_, path_);
      const int line = entry.first.Mark().line + 1;
      if (const auto [first, fresh] = lines.emplace(key, line); !fresh) {
        throw InputError(source_, line, qualified(key.c_str()),
                         "given twice (first on line " + std::to_string(first->second) + ")");
      }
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
  void operator()(const char* key, const T& field, const char* doc,
                  std::optional<Range> range = std::nullopt) {
    out_ << YAML::Key << key << YAML::Value;
    write(field);
    std::string comment = doc != nullptr ? doc : "";
    if (range) comment += (comment.empty() ? "in " : "; in ") + range->text();
    if (!comment.empty()) out_ << YAML::Comment(comment);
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

/// Checks a visitable struct's declared ranges, nested structs included.
class RangeChecker {
 public:
  RangeChecker(std::string source, std::string path)
      : source_(std::move(source)), path_(std::move(path)) {}

  template <typename T>
  void operator()(const char* key, T& field, const char* /*doc*/,
                  std::optional<Range> range = std::nullopt) {
    const std::string name = path_.empty() ? std::string(key) : path_ + "." + key;
    if constexpr (std::is_arithmetic_v<T>) {
      if (range && !range->contains(static_cast<double>(field))) {
        throw InputError(source_, 0, name, range->refusal(field));
      }
    } else if constexpr (requires(T t, RangeChecker c) { t.visit(c); }) {
      RangeChecker nested(source_, name);
      field.visit(nested);
    } else if constexpr (requires { typename T::value_type; }) {
      using Element = typename T::value_type;
      for (std::size_t i = 0; i < field.size(); ++i) {
        const std::string element = name + "[" + std::to_string(i) + "]";
        if constexpr (std::is_arithmetic_v<Element>) {
          if (range && !range->contains(static_cast<double>(field[i]))) {
            throw InputError(source_, 0, element, range->refusal(field[i]));
          }
        } else if constexpr (requires(Element e, RangeChecker c) { e.visit(c); }) {
          RangeChecker nested(source_, element);
          field[i].visit(nested);
        }
      }
    }
  }

 private:
  std::string source_;
  std::string path_;
};

/// Finds the range a struct declares for one of its fields.
struct RangeFinder {
  std::string key;
  std::optional<Range> found;
  template <typename T>
  void operator()(const char* k, T& field, const char* /*doc*/,
                  std::optional<Range> range = std::nullopt) {
    if (key == k) found = range;
    if constexpr (requires(T t, RangeFinder f) { t.visit(f); }) {
      const std::string prefix = std::string(k) + ".";
      if (key.compare(0, prefix.size(), prefix) == 0) {
        RangeFinder nested{key.substr(prefix.size()), std::nullopt};
        field.visit(nested);
        if (nested.found) found = nested.found;
      }
    }
  }
};

}  // namespace config_detail

/// The Range that Config's visit list declares for its field `key` (dotted for a nested
/// struct's field: "limits.low"; a command-line option
/// that sets the field takes the same); std::logic_error if it declares none.
template <typename Config>
Range declaredRange(const std::string& key) {
  Config config;
  config_detail::RangeFinder finder{key, std::nullopt};
  config.visit(finder);
  if (!finder.found) throw std::logic_error("no declared range for the config key " + key);
  return *finder.found;
}

/// Throws InputError(source, 0, key, ...) for the first field of `config` (nested structs
/// and lists included) outside its declared Range: for configs built or changed in code,
/// which the reader did not see.
template <typename Config>
void checkRanges(const Config& config, const std::string& source) {
  Config copy = config;  // visit() is not const: it also serves the reader
  config_detail::RangeChecker checker(source, "");
  copy.visit(checker);
}

/// The 1-based line of the dotted key `field` ("a.b[2].c") in the YAML file `path`, or 0 if
/// the file cannot be read or has no such key.
int yamlKeyLine(const std::string& path, const std::string& field);

/// `error` with the line of its field in its source when it has none and its source is a
/// YAML file that has the key (a check of a whole config, run after reading, knows the key
/// but not the line); otherwise `error` itself.
InputError withYamlLine(const InputError& error);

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
  requireReadableFile(path);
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
