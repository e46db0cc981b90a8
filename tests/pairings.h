#pragma once

// The four vendor pairings every cross-vendor test runs: Fast→Fast, Cyclone→Cyclone,
// Fast→Cyclone, Cyclone→Fast. `first` is the sending / plant side, `second` the answering /
// controller side; `index` offsets the test's block of DDS domain ids.

#include <ostream>
#include <string>

#include <gtest/gtest.h>

namespace riderless::testing {

struct Pairing {
  const char* first;
  const char* second;
  int index;
  friend void PrintTo(const Pairing& p, std::ostream* os) { *os << p.first << ":" << p.second; }
};

inline auto AllPairings() {
  return ::testing::Values(Pairing{"fastdds", "fastdds", 0}, Pairing{"cyclonedds", "cyclonedds", 1},
                           Pairing{"fastdds", "cyclonedds", 2}, Pairing{"cyclonedds", "fastdds", 3});
}

/// Test-name suffix: "<prefix_a>fastdds_<prefix_b>cyclonedds".
inline std::string PairingName(const Pairing& p, const std::string& a, const std::string& b) {
  return a + p.first + "_" + b + p.second;
}

}  // namespace riderless::testing
