#include "health_writers.h"

#include <utility>

namespace riderless::monitor {

HealthWriters::HealthWriters(Factory make, bool one_writer, std::uint32_t watched)
    : make_(std::move(make)), one_writer_(one_writer), watched_(watched) {
  // The watched bicycle's writer exists from the start, so that readers match it before the
  // first verdict (and a monitor that cannot publish fails at its start, not at its first alarm).
  writers_.emplace(watched_, make_(watched_));
}

bus::Writer<bus::Health>* HealthWriters::WriterFor(std::uint32_t bicycle_id) {
  if (one_writer_) bicycle_id = watched_;
  if (const auto it = writers_.find(bicycle_id); it != writers_.end()) return it->second.get();
  if (writers_.size() >= kMaxWriters || refused_.contains(bicycle_id)) {
    ++overflowed_;
    return writers_.at(watched_).get();
  }
  // Made on the monitor's loop, once per bicycle: creating a writer is local work (no wait on
  // the network), and the loop's deadline rules run on the times samples were taken, not on
  // when the loop got to them.
  try {
    return writers_.emplace(bicycle_id, make_(bicycle_id)).first->second.get();
  } catch (const bus::BusError&) {
    // Refused (by DDS Security's permissions, say): the verdict still goes out, in the
    // watched partition, rather than not at all; not asked again for this bicycle.
    if (refused_.size() < kMaxWriters) refused_.insert(bicycle_id);
    ++overflowed_;
    return writers_.at(watched_).get();
  }
}

bool HealthWriters::Write(const bus::Health& h) {
  bus::Writer<bus::Health>* w = WriterFor(h.bicycle_id);
  return w != nullptr && w->Write(h);
}

}  // namespace riderless::monitor
