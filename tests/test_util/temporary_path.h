#pragma once
// Temporary files of tests that run side by side.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace kart::test {

/// `name` in the system's temporary directory, prefixed with this process's id. ctest runs
/// each test in a process of its own, several at once, so a fixed name would be shared by
/// tests that write it at the same time.
inline std::string temporaryPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("kart_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

}  // namespace kart::test
