#pragma once

// The controller loop's inputs and outputs on the bus (private to riderless-controller).

#include <chrono>

#include "riderless/bus/bus.h"
#include "riderless/controller/controller_loop.h"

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
  bool WriteCommand(const bus::Command& c) override { return commands_.Write(c); }

 private:
  bus::Writer<bus::Command>& commands_;
};

}  // namespace riderless::controller
