// The plant's command arbitration (issue 24) under any sequence of commands from any writers:
// since riderless/command is SHARED, every participant on the domain reaches CommandArbiter
// with whatever it writes. The input is a script: each byte an operation, followed by what it
// needs (a period begun, a command offered from one of 4 writers or a raw 16-byte GUID, a
// decision). Invariants checked in every build: a decision's torque is finite and within the
// arbiter's limit, and never a writer reported as disagreeing is applied.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "riderless/plant/command_arbiter.h"

namespace {

using riderless::bus::Command;
using riderless::bus::WriterId;
using riderless::plant::CommandArbiter;
using riderless::plant::Decision;
using riderless::plant::Standing;
using riderless::plant::WriterReport;

class Script {
 public:
  Script(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  bool done() const { return p_ >= end_; }
  template <typename T>
  T Take() {
    T v{};
    const std::size_t n = std::min<std::size_t>(sizeof v, static_cast<std::size_t>(end_ - p_));
    std::memcpy(&v, p_, n);
    p_ += n;
    return v;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

WriterId Named(std::uint8_t n) {
  WriterId w;
  w.guid[0] = 0x01;
  w.guid[11] = n;
  w.guid[15] = 0x02;
  return w;
}

void Check(const CommandArbiter& a, const Decision& d) {
  if (!d.applied()) return;
  if (!std::isfinite(d.command.torque) || std::abs(d.command.torque) > a.config().max_abs_torque) {
    std::abort();
  }
  std::array<WriterReport, CommandArbiter::kCapacity> all;
  const std::size_t n = a.Writers(all);
  for (std::size_t i = 0; i < n; ++i) {
    if (all[i].writer == d.writer && all[i].standing == Standing::kDisagreeing) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CommandArbiter arbiter;
  Script s(data, size);
  std::uint64_t seq = 0;
  std::int64_t t = 1'000'000'000;
  while (!s.done()) {
    const auto op = s.Take<std::uint8_t>();
    switch (op % 4) {
      case 0:  // a new period (its sample time always increases, as the plant's does)
        seq += s.Take<std::uint8_t>() % 3;
        t += 1 + s.Take<std::uint16_t>();
        arbiter.BeginPeriod(seq, t);
        break;
      case 1:
      case 2: {  // a command: to a recent state or anything, from a known writer or any GUID
        WriterId w = Named(s.Take<std::uint8_t>() % 4);
        if (op % 4 == 2) w.guid = s.Take<std::array<std::uint8_t, 16>>();
        Command c;
        const auto back = s.Take<std::uint8_t>();
        c.state_sequence_number = back < 200 ? seq - back % 4 : s.Take<std::uint64_t>();
        c.state_sample_time_ns = back < 200 ? t - (back % 4) * 10'000'000 : s.Take<std::int64_t>();
        c.torque = s.Take<double>();
        c.ownership_strength = s.Take<std::int32_t>();
        c.source_id = s.Take<std::uint32_t>();
        c.failsafe = (s.Take<std::uint8_t>() & 1) != 0;
        const auto id = s.Take<std::array<char, 8>>();
        c.schedule_id = std::string_view(id.data(), id.size());
        arbiter.Offer(w, c, t + s.Take<std::uint16_t>());
        break;
      }
      default:
        Check(arbiter, arbiter.Decide());
        break;
    }
  }
  return 0;
}
