#pragma once
// Shared by the libFuzzer targets: the fuzzer's bytes as the file a loader reads, and the
// one outcome besides success that a loader may have, an InputError. Any other exception,
// a crash, a sanitizer report or a hang is a finding.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "common/input_error.h"

namespace kart::fuzz {

/// Writes `data` to a file of this process (in TMPDIR, else /tmp) ending in `suffix`, runs
/// `load(path)` and swallows an InputError, the loader's answer to bad input.
template <class Load>
void loadFromBytes(const std::uint8_t* data, std::size_t size, const char* suffix,
                   const Load& load) {
  static const std::string path = [suffix] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/kart_fuzz_" +
           std::to_string(::getpid()) + suffix;
  }();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    load(path);
  } catch (const InputError&) {
    // bad input, said so: the contract
  }
}

}  // namespace kart::fuzz
