#include "common/json_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "common/input_error.h"

namespace kart {

nlohmann::json readJsonFile(const std::string& path) {
  requireReadableFile(path);
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {  // a syntax error: its byte gives the line
    const auto end = text.begin() + static_cast<std::ptrdiff_t>(std::min(e.byte, text.size()));
    const int line = 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
    throw InputError(path, line, "", std::string("not valid JSON: ") + e.what());
  } catch (const nlohmann::json::exception& e) {  // a number out of range
    throw InputError(path, 0, "", std::string("not valid JSON: ") + e.what());
  }
}

void JsonFieldReader::fail(const std::string& field, const std::string& reason) const {
  throw InputError(source_, 0, field, reason);
}

const nlohmann::json& JsonFieldReader::member(const nlohmann::json& node, const std::string& key,
                                              const std::string& path) const {
  if (!node.is_object() || !node.contains(key)) fail(join(path, key), "missing");
  return node.at(key);
}

double JsonFieldReader::number(const nlohmann::json& value, const std::string& field,
                               bool positive) const {
  if (!value.is_number()) fail(field, "must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) fail(field, "must be finite");
  if (positive && !(x > 0.0)) fail(field, "must be positive");
  return x;
}

std::string JsonFieldReader::text(const nlohmann::json& value, const std::string& field) const {
  if (!value.is_string()) fail(field, "must be a string");
  return value.get<std::string>();
}

Eigen::VectorXd JsonFieldReader::vector(const nlohmann::json& value, const std::string& field,
                                        Eigen::Index size, bool positive) const {
  if (!value.is_array()) fail(field, "must be an array of numbers");
  if (size >= 0 && static_cast<Eigen::Index>(value.size()) != size) {
    fail(field,
         "must have " + std::to_string(size) + " entries, has " + std::to_string(value.size()));
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(value.size()));
  for (std::size_t i = 0; i < value.size(); ++i) {
    out(static_cast<Eigen::Index>(i)) =
        number(value[i], field + "[" + std::to_string(i) + "]", positive);
  }
  return out;
}

}  // namespace kart
