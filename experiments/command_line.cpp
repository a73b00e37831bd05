// CLI11's errors in the command line's one error style (experiments/commands.h).

#include <cstdio>
#include <string>

#include "experiments/commands.h"

namespace kart::cli {
namespace {

bool startsWith(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string commandLineErrorLine(const CLI::ParseError& error) {
  std::string what = error.what();  // not const: returned by move
  // "--track is required", "A subcommand is required"
  if (const std::string tail = " is required"; endsWith(what, tail)) {
    const std::string name = what.substr(0, what.size() - tail.size());
    if (startsWith(name, "-")) return name + ": is required";
    return "a subcommand is required (see --help)";
  }
  // "The value x is not an allowed value for --laps"
  if (const std::string head = "The value ", middle = " is not an allowed value for ";
      startsWith(what, head) && what.find(middle) != std::string::npos) {
    const std::size_t at = what.find(middle);
    return what.substr(at + middle.size()) + ": '" + what.substr(head.size(), at - head.size()) +
           "' is not a valid value";
  }
  // "Could not convert: --laps = x"
  if (const std::string head = "Could not convert: "; startsWith(what, head)) {
    const std::string rest = what.substr(head.size());
    const std::size_t equals = rest.find(" = ");
    if (equals != std::string::npos) {
      return rest.substr(0, equals) + ": cannot read '" + rest.substr(equals + 3) + "'";
    }
  }
  // "The following argument was not expected: x", "... were not expected: x y"
  for (const std::string head : {"The following argument was not expected: ",
                                 "The following arguments were not expected: "}) {
    if (startsWith(what, head)) return what.substr(head.size()) + ": unexpected (see --help)";
  }
  // "Expected exactly 1 arguments to --out, got 0"; validators' "--step: reason" as it is
  if (const std::string head = " arguments to ", tail = ", got ";
      what.find(head) != std::string::npos && what.find(tail) != std::string::npos) {
    const std::size_t begin = what.find(head) + head.size();
    const std::size_t end = what.find(tail, begin);
    return what.substr(begin, end - begin) + ": needs a value";
  }
  return what;
}

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace kart::cli
