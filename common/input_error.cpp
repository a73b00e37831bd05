#include "common/input_error.h"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace kart {

std::string InputError::format(const std::string& source, int line, const std::string& field,
                               const std::string& reason) {
  std::ostringstream text;
  text << source;
  if (line > 0) text << ":" << line;
  text << ": ";
  if (!field.empty()) text << field << ": ";
  text << reason;
  return text.str();
}

void requireReadableFile(const std::string& path, const std::string& what) {
  if (path.empty()) throw InputError("<command line>", 0, "", "an empty " + what + " path");
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) {
    throw InputError(path, 0, "", "cannot open " + what + ": no such file");
  }
  if (std::filesystem::is_directory(status)) {
    throw InputError(path, 0, "", "cannot open " + what + ": is a directory, not a file");
  }
}

void requirePositive(double value, const std::string& source, const std::string& field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream reason;
    reason << "must be positive, found " << value;
    throw InputError(source, 0, field, reason.str());
  }
}

void requireNonNegative(double value, const std::string& source, const std::string& field) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    std::ostringstream reason;
    reason << "must be a number >= 0, found " << value;
    throw InputError(source, 0, field, reason.str());
  }
}

}  // namespace kart
