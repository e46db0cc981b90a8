#pragma once

// A plant and a controller balancing the paper's bicycle on a domain for the length of a
// test (real processes, realtime mode), for tests of the tools that watch the bus.

#include <signal.h>

#include <chrono>
#include <string>

#include "process.h"

namespace riderless::testing {

struct RunningServices {
  RunningServices(int domain, const std::string& plant_mw, const std::string& controller_mw,
                  double seconds = 20)
      : controller({BinDir() + "/riderless-controller", "--middleware", controller_mw,
                    "--domain", std::to_string(domain)}),
        plant({BinDir() + "/riderless-plant", "--middleware", plant_mw, "--domain",
               std::to_string(domain), "--scenario", "paper-controlled", "--mode", "realtime",
               "--duration", std::to_string(seconds)}) {}
  ~RunningServices() {
    plant.Stop(SIGINT, std::chrono::seconds(5));
    controller.Stop(SIGINT, std::chrono::seconds(5));
  }
  Process controller, plant;
};

}  // namespace riderless::testing
