#pragma once

// The bus's messages as JSON objects, one key per IDL field with the IDL's name, in the
// IDL's order and units (SI, ns); the health level as its name. For `riderless echo`.

#include <nlohmann/json.hpp>

#include "riderless/bus/messages.h"

namespace riderless::tools {

nlohmann::ordered_json ToJson(const bus::State& m);
nlohmann::ordered_json ToJson(const bus::Command& m);
nlohmann::ordered_json ToJson(const bus::Health& m);
nlohmann::ordered_json ToJson(const bus::GainSchedule& m);
nlohmann::ordered_json ToJson(const bus::GainScheduleAck& m);

/// One line for people: "key=value key=value ..." (long strings cut to `max_string`).
std::string HumanLine(const nlohmann::ordered_json& object, std::size_t max_string = 60);

}  // namespace riderless::tools
