#pragma once

// riderless-board-emulator's firmware: a version-2 (or, --protocol 1, version-1) board (board/PROTOCOL.md) in front of the
// simulated bicycle. Every period on its own clock it samples the raw sensors, sends the
// SENSOR frame (after the time its bytes take at the baud rate), applies each valid COMMAND
// as it arrives (again after its bytes' wire time) and zeroes the motor when no valid host
// frame came for 2 periods. Faults on demand: corrupted bytes, dropped frames, a stalled
// firmware, an unplugged cable, a host at the wrong baud rate. Private to plant/.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/board/calibration.h"
#include "riderless/plant/bicycle_simulator.h"

namespace riderless::plant {

struct EmulatorOptions {
  std::string link;           ///< where the symlink to the pty goes
  int baud = 460800;          ///< the board's UART
  double duration_s = 10.5;   ///< the run, from the release
  double corrupt_rate = 0;    ///< probability per byte, both ways, of one flipped bit
  double drop_rate = 0;       ///< probability per SENSOR frame of not sending it
  double stall_at_s = -1;     ///< the firmware hangs at this run time (s; < 0: never) ...
  double stall_ms = 0;        ///< ... for this long: no frames, no commands read
  double unplug_at_s = -1;    ///< the cable is pulled at this run time (s; < 0: never) ...
  double unplug_ms = 0;       ///< ... and plugged back (a new pty) after this long
  double hold_s = 0;          ///< the operator holds the bicycle this long after READY
  double wait_host_s = 60;    ///< no READY from a host by then: give up
  double linger_s = 0.5;      ///< after the run: frames with RUN_OVER this long, then exit
  std::uint64_t seed = 1;     ///< sensor noise and fault injection
  int protocol = 2;           ///< the board's protocol version: 2 (with the accelerometer) or 1
};

class BoardEmulator {
 public:
  /// `sim` without its own sensor chain (the emulator's raw sensors take its place).
  BoardEmulator(BicycleSimulator& sim, const SensorConfig& noise, const EmulatorOptions& options,
                const board::Calibration& calibration = {});

  /// Runs until the run is over and lingered, a shutdown signal, or no host READY by
  /// wait_host_s (then "released" is false). Returns the summary.
  nlohmann::json Run();

 private:
  struct Impl;
  BicycleSimulator& sim_;
  SensorConfig noise_;
  EmulatorOptions o_;
  board::Calibration cal_;
};

}  // namespace riderless::plant
