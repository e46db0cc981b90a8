#pragma once

// The controller loop's inputs and outputs on the bus (private to riderless-controller).

#include <chrono>

#include "riderless/bus/bus.h"
#include "riderless/controller/controller_loop.h"
#include "riderless/live/metrics.h"

namespace riderless::controller {

class BusLoopInputs final : public LoopInputs {
 public:
  explicit BusLoopInputs(bus::Reader<bus::State>& states) : states_(states) {}
  bool WaitForState(std::chrono::nanoseconds timeout) override { return states_.Wait(timeout); }
  bool TakeState(bus::State& out) override { return states_.Take(out); }
  std::int64_t NowNs() override { return bus::MonotonicNowNs(); }

 private:
  bus::Reader<bus::State>& states_;
};

class BusLoopOutputs final : public LoopOutputs {
 public:
  explicit BusLoopOutputs(bus::Writer<bus::Command>& commands) : commands_(commands) {}
  bool WriteCommand(const bus::Command& c) override {
    // A failsafe command for want of a state computed nothing (compute_time_ns 0); every
    // answer did. Observe is lock-free and allocation-free.
    if (compute_seconds_ != nullptr && c.compute_time_ns > 0) {
      compute_seconds_->Observe(static_cast<double>(c.compute_time_ns) / 1e9);
    }
    return commands_.Write(c);
  }
  /// --http: where each answer's compute time goes. Set before the loop starts.
  void ObserveComputeInto(live::Histogram* h) { compute_seconds_ = h; }

 private:
  bus::Writer<bus::Command>& commands_;
  live::Histogram* compute_seconds_ = nullptr;
};

}  // namespace riderless::controller
