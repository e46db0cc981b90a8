// The two baseline parsers of riderless-bench: ddsperf's text output and cyclictest's JSON.
// The first input byte picks which; either yields figures or nothing, never a crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "riderless/bench/baselines.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    (void)riderless::bench::ParseDdsperfOutput(text);
  } else {
    (void)riderless::bench::ParseCyclictestJson(text);
  }
  return 0;
}
