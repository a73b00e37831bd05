#include "common/config.h"

#include <cstdlib>
#include <filesystem>

namespace kart {

int yamlKeyLine(const std::string& path, const std::string& field) {
  std::error_code error;
  const std::filesystem::path file(path);
  if (field.empty() || (file.extension() != ".yaml" && file.extension() != ".yml") ||
      !std::filesystem::is_regular_file(file, error)) {
    return 0;
  }
  YAML::Node node;
  try {
    node = YAML::LoadFile(path);
  } catch (const YAML::Exception&) {
    return 0;
  }
  int line = 0;
  std::size_t begin = 0;
  while (begin <= field.size()) {
    const std::size_t dot = field.find('.', begin);
    const std::string part =
        field.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    const std::size_t bracket = part.find('[');
    if (!node.IsMap()) return line;
    bool found = false;
    for (const auto& entry : node) {
      if (entry.first.IsScalar() && entry.first.Scalar() == part.substr(0, bracket)) {
        node = entry.second;
        line = entry.first.Mark().line + 1;
        found = true;
        break;
      }
    }
    if (!found) return 0;
    for (std::size_t open = bracket; open != std::string::npos; open = part.find('[', open + 1)) {
      const std::size_t index = std::strtoul(part.c_str() + open + 1, nullptr, 10);
      if (!node.IsSequence() || index >= node.size()) return line;
      node = node[index];
      line = node.Mark().line + 1;
    }
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  return line;
}

InputError withYamlLine(const InputError& error) {
  if (error.line() > 0) return error;
  const int line = yamlKeyLine(error.source(), error.field());
  if (line == 0) return error;
  return InputError(error.source(), line, error.field(), error.reason());
}

}  // namespace kart
