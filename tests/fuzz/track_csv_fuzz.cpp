// Fuzzes the track file reader (tracks/track.h): the centre line, widths and geometry checks.
#include "tests/fuzz/fuzz_input.h"
#include "tracks/track.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kart::fuzz::loadFromBytes(data, size, ".csv", [](const std::string& path) {
    static_cast<void>(kart::loadTrack(path));
  });
  return 0;
}
