#pragma once

// riderless-monitor's Health writers (private to it). A monitor of one bicycle publishes in
// that bicycle's partition. A monitor of every bicycle (riderless run --bicycles) publishes
// each bicycle's verdicts in that bicycle's own partition, riderless/bicycle/<id>, so that
// whoever watches one bicycle of a fleet (riderless echo --bicycle-id 7 riderless/health, a
// dashboard of bicycle 7) reads its health, and a reader of riderless/bicycle/* reads each
// sample once. Without per-bicycle partitions one writer carries every bicycle.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>

#include "riderless/bus/bus.h"

namespace riderless::monitor {

class HealthWriters {
 public:
  using Factory = std::function<std::unique_ptr<bus::Writer<bus::Health>>(std::uint32_t bicycle_id)>;

  /// `one_writer`: every sample through the writer of bicycle `watched` (a monitor of one
  /// bicycle, or a bus without per-bicycle partitions); otherwise one writer per bicycle
  /// id, made by `make` when that bicycle's first verdict is written.
  HealthWriters(Factory make, bool one_writer, std::uint32_t watched);

  /// Writes `h` through its bicycle's writer. Bicycles past kMaxWriters (ids come from the
  /// bus, which anyone can write to), and any whose writer the middleware refused, share the
  /// writer of bicycle `watched`, counted in overflowed(). False when the middleware refused the sample or a writer could not be made.
  bool Write(const bus::Health& h);

  std::size_t writers() const { return writers_.size(); }
  std::uint64_t overflowed() const { return overflowed_; }

  /// Writers per monitor: as many as the live view has pages of bicycles.
  static constexpr std::size_t kMaxWriters = 256;

 private:
  bus::Writer<bus::Health>* WriterFor(std::uint32_t bicycle_id);

  Factory make_;
  bool one_writer_;
  std::uint32_t watched_;
  std::map<std::uint32_t, std::unique_ptr<bus::Writer<bus::Health>>> writers_;
  std::set<std::uint32_t> refused_;  ///< bicycles whose writer the middleware refused
  std::uint64_t overflowed_ = 0;
};

}  // namespace riderless::monitor
