#include "common/input_error.h"

#include <cmath>
#include <sstream>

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
