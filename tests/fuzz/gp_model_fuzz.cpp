// Fuzzes the kart-gp/1 model file reader (models/gp_model_file.h).
#include "models/gp_model_file.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  kart::fuzz::loadFromBytes(data, size, ".json", [](const std::string& path) {
    static_cast<void>(kart::loadGpModel(path));
  });
  return 0;
}
