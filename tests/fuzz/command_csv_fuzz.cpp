// Fuzzes the open-loop command schedule reader (sim/open_loop.h).
#include "sim/open_loop.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kart::fuzz::loadFromBytes(data, size, ".csv", [](const std::string& path) {
    static_cast<void>(kart::sim::loadSchedule(path));
  });
  return 0;
}
