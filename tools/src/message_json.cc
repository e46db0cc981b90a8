#include "message_json.h"

#include <cmath>
#include <sstream>

namespace riderless::tools {

// Ordered: echo's lines keep the IDL's field order, to be read beside it.
using Ordered = nlohmann::ordered_json;

nlohmann::ordered_json ToJson(const bus::State& m) {
  Ordered o;
  o["bicycle_id"] = m.bicycle_id;
  o["source_id"] = m.source_id;
  o["sequence_number"] = m.sequence_number;
  o["sample_time_ns"] = m.sample_time_ns;
  o["phi"] = m.phi;
  o["delta"] = m.delta;
  o["phi_dot"] = m.phi_dot;
  o["delta_dot"] = m.delta_dot;
  o["speed"] = m.speed;
  o["applied_torque"] = m.applied_torque;
  o["roll_disturbance"] = m.roll_disturbance;
  o["command_latency_ns"] = m.command_latency_ns;
  o["commands_late"] = m.commands_late;
  o["commands_missing"] = m.commands_missing;
  o["commands_rejected"] = m.commands_rejected;
  o["model_name"] = m.model_name.str();
  o["actuator_limit"] = m.actuator_limit;
  o["run_ended"] = m.run_ended;
  o["link_lost"] = m.link_lost;
  o["link_errors"] = m.link_errors;
  o["commander"] = m.commander.str();
  o["commander_source_id"] = m.commander_source_id;
  o["commander_changes"] = m.commander_changes;
  o["foreign_commands"] = m.foreign_commands;
  o["foreign_writer"] = m.foreign_writer.str();
  return o;
}

nlohmann::ordered_json ToJson(const bus::Command& m) {
  Ordered o;
  o["bicycle_id"] = m.bicycle_id;
  o["source_id"] = m.source_id;
  o["state_sequence_number"] = m.state_sequence_number;
  o["state_sample_time_ns"] = m.state_sample_time_ns;
  o["sent_time_ns"] = m.sent_time_ns;
  o["compute_time_ns"] = m.compute_time_ns;
  o["torque"] = m.torque;
  o["torque_unsaturated"] = m.torque_unsaturated;
  o["saturated"] = m.saturated;
  o["speed_clamped"] = m.speed_clamped;
  o["failsafe"] = m.failsafe;
  o["schedule_id"] = m.schedule_id.str();
  o["ownership_strength"] = m.ownership_strength;
  return o;
}

nlohmann::ordered_json ToJson(const bus::Health& m) {
  Ordered o;
  o["bicycle_id"] = m.bicycle_id;
  o["source_id"] = m.source_id;
  o["time_ns"] = m.time_ns;
  o["rule"] = m.rule.str();
  o["level"] = std::string(bus::ToString(m.level));
  o["subject"] = m.subject.str();
  o["value"] = m.value;
  o["message"] = m.message.str();
  return o;
}

nlohmann::ordered_json ToJson(const bus::GainSchedule& m) {
  Ordered o;
  o["bicycle_id"] = m.bicycle_id;
  o["request_id"] = m.request_id;
  o["schedule_id"] = m.schedule_id.str();
  o["document"] = m.document;
  return o;
}

nlohmann::ordered_json ToJson(const bus::GainScheduleAck& m) {
  Ordered o;
  o["bicycle_id"] = m.bicycle_id;
  o["source_id"] = m.source_id;
  o["request_id"] = m.request_id;
  o["schedule_id"] = m.schedule_id.str();
  o["accepted"] = m.accepted;
  o["active_schedule_id"] = m.active_schedule_id.str();
  o["reason"] = m.reason.str();
  return o;
}

std::string JsonLine(const nlohmann::ordered_json& object) {
  return object.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

std::string HumanLine(const nlohmann::ordered_json& object, std::size_t max_string) {
  std::ostringstream out;
  bool first = true;
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!first) out << ' ';
    first = false;
    out << it.key() << '=';
    if (it->is_string()) {
      const std::string& s = it->get_ref<const std::string&>();
      // Quoted and escaped as JSON: a sample's text cannot start a line or a terminal
      // escape of its own.
      const nlohmann::ordered_json cut = s.size() > max_string ? s.substr(0, max_string) : s;
      out << cut.dump(-1, ' ', true, nlohmann::ordered_json::error_handler_t::replace);
      if (s.size() > max_string) out << "… (" << s.size() << " bytes)";
    } else {
      out << it->dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
    }
  }
  return out.str();
}

}  // namespace riderless::tools
