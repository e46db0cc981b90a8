// The plant record CSV (plant/README.md, "Record"), as the tests and the swap benchmark read it.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "riderless/plant/recorder.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const riderless::plant::Record r = riderless::plant::ParseRecord(text, "fuzz.csv");
    if (r.columns == riderless::plant::RecordColumns::kWithLegs) {
      (void)riderless::plant::MissedPeriods(r, 10'000'000);
    }
  } catch (const std::runtime_error&) {  // what ReadRecordFile documents for a bad record
  }
  return 0;
}
