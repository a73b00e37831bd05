#include "common/json_file.h"

#include <cmath>
#include <fstream>

#include "common/input_error.h"

namespace kart {

nlohmann::json readJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // a syntax error, a number out of range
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
