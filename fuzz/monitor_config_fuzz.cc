// The monitor's configuration file (monitor/README.md).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "riderless/monitor/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  riderless::monitor::MonitorConfig config;
  try {
    riderless::monitor::ApplyConfigJson(text, "fuzz.json", config);
  } catch (const riderless::monitor::ConfigError&) {
  }
  return 0;
}
