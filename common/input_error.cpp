#include "common/input_error.h"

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

}  // namespace kart
