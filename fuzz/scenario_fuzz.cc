// The plant's scenario file (plant/README.md). Speed-profile paths it names are looked up in
// a folder that does not exist, so the fuzzer reaches the refusal, not the disk.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "riderless/plant/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)riderless::plant::ParseScenario(text, "fuzz.json", "/nonexistent-riderless-fuzz");
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {  // a named speed-profile file that cannot be opened
  }
  return 0;
}
