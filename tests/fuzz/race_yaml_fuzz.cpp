// Fuzzes the YAML config reader (common/config.h) on the largest config, a race's
// (experiments/race.h: the controller's settings, the simulator's, the latency), and its
// validation.
#include "common/config.h"
#include "experiments/race.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kart::fuzz::loadFromBytes(data, size, ".yaml", [](const std::string& path) {
    kart::experiments::RaceConfig config;
    kart::loadConfigFile(path, config);
    kart::experiments::validateRaceConfig(config, path);
  });
  return 0;
}
