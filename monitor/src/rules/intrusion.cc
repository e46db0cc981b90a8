#include "rules/intrusion.h"

#include "rules/format.h"

namespace riderless::monitor {

void IntrusionRule::OnStatus(const bus::PlantStatus& s, std::int64_t now) {
  if (s.source_id != plant_) foreign_ = 0;
  plant_ = s.source_id;
  if (s.foreign_commands > foreign_) {
    const std::uint64_t added = s.foreign_commands - foreign_;
    foreign_ = s.foreign_commands;
    last_rise_ns_ = now;
    const std::string writer = s.foreign_writer.str();
    const bool changed = intrusion_.Force(Level::kError);
    if (changed || writer != writer_) {
      writer_ = writer;
      Emit(intrusion_, changed ? intrusion_.previous() : intrusion_.level(), writer_, 0,
           static_cast<double>(foreign_), now,
           Fmt("foreign commander %s: %llu command(s) disagreeing with controller %u, not "
               "applied by the plant (%llu in all)",
               writer_.c_str(), static_cast<unsigned long long>(added), s.commander_source_id,
               static_cast<unsigned long long>(foreign_)));
    }
  }
  const std::string commander = s.commander.str();
  if (!commander.empty() && commander != commander_) {
    if (!commander_.empty()) {
      Emit(intrusion_, intrusion_.level(), "controller", s.commander_source_id,
           static_cast<double>(s.commander_changes), now,
           Fmt("controller %u (%s) in charge, took over from controller %u (%s); %llu "
               "change(s) of controller in this run",
               s.commander_source_id, commander.c_str(), commander_source_, commander_.c_str(),
               static_cast<unsigned long long>(s.commander_changes)));
    } else {
      Emit(intrusion_, intrusion_.level(), "controller", s.commander_source_id, 0, now,
           Fmt("controller %u (%s) in charge", s.commander_source_id, commander.c_str()));
    }
    commander_ = commander;
  }
  commander_source_ = s.commander_source_id;
}

void IntrusionRule::Tick(std::int64_t now) {
  if (intrusion_.level() == Level::kError && now - last_rise_ns_ >= config().clear_hold_ns &&
      intrusion_.Force(Level::kOk)) {
    Emit(intrusion_, intrusion_.previous(), writer_, 0, static_cast<double>(foreign_), now,
         Fmt("no foreign command for %.1f s (%llu in all, none applied)",
             Sec(config().clear_hold_ns), static_cast<unsigned long long>(foreign_)));
  }
}

}  // namespace riderless::monitor
