#pragma once
// Errors for bad user input (a file, a config, a command-line value). The library throws
// these; the command line turns one into a single clear line and exit status 2. Broken
// invariants (bugs) are not input errors, and solver or plant outcomes are status values.

#include <stdexcept>
#include <string>

namespace kart {

/// Bad user input, located as precisely as known: "file:line: field: reason".
class InputError : public std::runtime_error {
 public:
  /// `source` is the file path (or a name such as "<inline>"); `line` is 1-based, 0 if the
  /// error is not tied to one line; `field` names the column, key or option ("" if none).
  InputError(std::string source, int line, std::string field, const std::string& reason)
      : std::runtime_error(format(source, line, field, reason)),
        source_(std::move(source)),
        line_(line),
        field_(std::move(field)),
        reason_(reason) {}

  /// The file path or source name.
  const std::string& source() const { return source_; }
  /// The 1-based line, or 0.
  int line() const { return line_; }
  /// The column, key or option at fault, or "".
  const std::string& field() const { return field_; }
  /// What is wrong, without the location.
  const std::string& reason() const { return reason_; }

 private:
  static std::string format(const std::string& source, int line, const std::string& field,
                            const std::string& reason);

  std::string source_;
  int line_;
  std::string field_;
  std::string reason_;
};

/// Runs `check` (a nested config's check) and rethrows its InputError with the field under
/// `key`, the nested config's key in its parent ("ocp" + "grid": "ocp.grid").
template <typename Check>
void withKeyPrefix(const std::string& key, Check&& check) {
  try {
    check();
  } catch (const InputError& e) {
    throw InputError(e.source(), e.line(), e.field().empty() ? key : key + "." + e.field(),
                     e.reason());
  }
}

/// Throws InputError(path, 0, "", reason) unless `path` names an existing regular file (or a
/// link to one, or a device such as /dev/stdin): "no such file", "is a directory, not a file".
/// `what` names the file's role in the message ("track file").
void requireReadableFile(const std::string& path, const std::string& what = "file");

/// Throws InputError(source, 0, field, ...) unless `value` is finite and > 0.
void requirePositive(double value, const std::string& source, const std::string& field);

/// Throws InputError(source, 0, field, ...) unless `value` is finite and >= 0.
void requireNonNegative(double value, const std::string& source, const std::string& field);

}  // namespace kart
