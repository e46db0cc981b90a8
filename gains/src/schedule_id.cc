#include <cstdint>
#include <iomanip>
#include <sstream>

#include "riderless/gains/gain_schedule.h"

// ComputeScheduleId: a content hash of what the gains are, apart from the parser.

namespace riderless::gains {
namespace {

std::uint64_t Fnv1a(std::uint64_t h, const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

std::string ComputeScheduleId(const GainSchedule& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const auto& v) { h = Fnv1a(h, v.data(), sizeof(double) * v.size()); };
  h = Fnv1a(h, s.model.name().data(), s.model.name().size());
  mix(s.model.A0());
  mix(s.model.A1());
  mix(s.model.A2());
  mix(s.model.B());
  mix(s.model.E());
  h = Fnv1a(h, s.speeds.data(), sizeof(double) * s.speeds.size());
  for (const auto& k : s.K) mix(k);
  for (const auto& y : s.Y) mix(y);
  for (const auto& k : s.Kbar) mix(k);
  for (const auto& row : s.held) mix(row);
  if (!s.held.empty()) h = Fnv1a(h, &s.design.delay_ms, sizeof(double));  // what is certified
  const int interp = static_cast<int>(s.interpolation);
  h = Fnv1a(h, &interp, sizeof interp);
  h = Fnv1a(h, s.certified_range.data(), sizeof(double) * 2);
  std::ostringstream os;
  os << (s.label.empty() ? "schedule" : s.label) << '-' << std::hex << std::setw(16)
     << std::setfill('0') << h;
  return os.str();
}

}  // namespace riderless::gains
