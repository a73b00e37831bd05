// Fuzzes the GP data set reader (experiments/train.h), the input of `kart train`.
#include "experiments/train.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kart::fuzz::loadFromBytes(data, size, ".csv", [](const std::string& path) {
    static_cast<void>(kart::experiments::loadGpData(path));
  });
  return 0;
}
