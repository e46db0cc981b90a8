// The speed-profile CSV ("t,v" lines, plant/README.md); an accepted profile is also sampled.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "riderless/plant/speed_profile.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto p = riderless::plant::SpeedProfile::FromCsvText(text, "fuzz.csv", 0.5);
    for (double t : {-1.0, 0.0, 0.5, 10.0, 1e9}) {
      (void)p.At(t);
      (void)p.SlopeAt(t);
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
