#pragma once

// riderless-plant --hardware: the plant service as the gateway to a bicycle's board. The
// same PlantLoop and bus command source as the simulated plant's real-time mode; the board's
// frames pace the periods instead of a timer. Private to plant/.

#include <nlohmann/json.hpp>

#include "plant_service.h"
#include "riderless/plant/hardware_gateway.h"

namespace riderless::plant {

struct HardwareRunOptions {
  double connect_timeout_s = 10;  ///< for the board's first valid frame
  double standstill_s = 1.0;      ///< still frames for the gyro bias before the run
  double standstill_wait_s = 30;  ///< the bicycle must stand still within this
};

/// Connects, estimates the gyro bias at standstill, shakes hands with the controller, tells
/// the board READY and runs until the duration, a fall, the board's RUN_OVER or a shutdown
/// signal. Returns the run summary plus "link" (the gateway's counters and round trips).
nlohmann::json RunOnHardware(HardwareGateway& gateway, const BusRunOptions& bus,
                             const HardwareRunOptions& hardware);

}  // namespace riderless::plant
