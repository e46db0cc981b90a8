#include "live_view.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/live/sample_ring.h"

namespace riderless::live::assets {
extern const std::string_view kDashboardHtml;  // dashboard/index.html, embedded at build time
}

namespace riderless::monitor {

namespace {

constexpr std::size_t kMaxHealthSlots = 64;   // (rule, subject) pairs per bicycle
constexpr std::size_t kRingSamples = 1024;    // 10 s at the 10 ms period
constexpr std::size_t kFirstEventSamples = 1000;
constexpr std::size_t kEventSamples = 200;

// t (s, plant clock, from the first state seen), φ, δ, T_δ, v, command latency (s; NaN: none).
using Ring = live::SampleRing<6>;

}  // namespace

struct HealthSlot {
  std::string rule, subject;  // immutable once published
  std::atomic<std::uint8_t> level{0};
  live::Gauge* gauge = nullptr;
};

struct BicycleView {
  BicycleView(live::Registry& r, std::uint32_t bicycle_id)
      : id(bicycle_id),
        labels{{"bicycle_id", std::to_string(bicycle_id)}},
        roll(r.AddGauge("riderless_roll_radians", "Roll angle phi of the latest state.", labels)),
        steer(r.AddGauge("riderless_steer_radians", "Steer angle delta of the latest state.", labels)),
        torque(r.AddGauge("riderless_steer_torque_newton_meters",
                          "Steering torque T_delta the plant applied over the last period.", labels)),
        speed(r.AddGauge("riderless_speed_meters_per_second", "Forward speed v.", labels)),
        latency(r.AddHistogram("riderless_command_latency_seconds",
                               "State sample to command arrival, on the plant's clock.",
                               live::LatencyBucketsSeconds(), labels)),
        late(r.AddCounter("riderless_plant_commands_late_total",
                          "Commands that arrived after their period ended (the plant's count).",
                          labels)),
        missing(r.AddCounter("riderless_plant_commands_missing_total",
                             "Periods whose command never arrived (the plant's count).", labels)),
        rejected(r.AddCounter("riderless_plant_commands_rejected_total",
                              "Commands the plant refused as non-finite or implausible.", labels)),
        states(r.AddCounter("riderless_states_received_total", "States the monitor took.", labels)),
        commands(r.AddCounter("riderless_commands_received_total", "Commands the monitor took.",
                              labels)),
        saturated(r.AddCounter("riderless_saturated_commands_total",
                               "Commands whose K(v)x exceeded the actuator limit.", labels)),
        saturation_s(r.AddCounter("riderless_saturation_seconds_total",
                                  "Time the steering torque was saturated.", labels)),
        failsafe(r.AddCounter("riderless_failsafe_commands_total",
                              "Zero-torque commands sent for want of a valid state.", labels)),
        schedule(r.AddInfo("riderless_schedule_info",
                           "The gain schedule of the latest command.", labels, "schedule_id")),
        controller(r.AddInfo("riderless_controller_in_charge_info",
                             "The controller process (source_id) whose commands the plant "
                             "applies (PlantStatus.commander_source_id; before the plant says, the "
                             "latest command's).",
                             labels, "source_id")),
        commander_changes(r.AddCounter("riderless_commander_changes_total",
                                       "Takeovers after the handshake: another controller put in "
                                       "charge (the plant's count).",
                                       labels)),
        foreign_commands(r.AddCounter("riderless_foreign_commands_total",
                                      "Commands from writers that disagreed with the one in "
                                      "charge, never applied (the plant's count).",
                                      labels)),
        link_lost(r.AddGauge("riderless_link_lost",
                             "1 while the hardware gateway's serial link is down (no measurement).",
                             labels)),
        link_errors(r.AddCounter("riderless_link_errors_total",
                                 "Frames the board link refused or lost (the plant's count).",
                                 labels)),
        samples(kRingSamples) {
    for (int i = 0; i < kRuleCount; ++i) {
      live::Labels l = labels;
      l.emplace_back("rule", std::string(RuleName(static_cast<Rule>(i))));
      rule_level[i] = &r.AddGauge("riderless_health_level",
                                  "Worst health level of a rule over its subjects: 0 OK, 1 WARN, "
                                  "2 ERROR, 3 STALE.",
                                  l);
    }
  }

  std::uint32_t id;
  live::Labels labels;
  live::Gauge &roll, &steer, &torque, &speed;
  live::Histogram& latency;
  live::Counter &late, &missing, &rejected, &states, &commands, &saturated, &saturation_s,
      &failsafe;
  live::Info &schedule, &controller;
  live::Counter &commander_changes, &foreign_commands;
  live::Gauge& link_lost;
  live::Counter& link_errors;
  live::Gauge* rule_level[kRuleCount] = {};
  HealthSlot health[kMaxHealthSlots];
  std::atomic<std::size_t> health_count{0};
  Ring samples;
  live::TextSlot model;
  std::atomic<double> actuator_limit{0};
  std::atomic<std::int64_t> t0_ns{std::numeric_limits<std::int64_t>::min()};
  live::TextSlot foreign_writer;  // the last writer reported as disagreeing with the one in charge
  std::uint32_t controller_source = 0;  // main thread only: shown in controller
  std::uint32_t commander_source = 0;   // main thread only: the plant's, 0 while unknown
};

LiveView::LiveView(live::Registry& registry, std::int64_t period_ns)
    : registry_(registry),
      period_s_(static_cast<double>(period_ns) / 1e9),
      bicycles_(std::make_unique<std::atomic<BicycleView*>[]>(kMaxBicycles)),
      states_(registry.AddCounter("riderless_monitor_states_total", "States the monitor took.")),
      commands_(registry.AddCounter("riderless_monitor_commands_total",
                                    "Commands the monitor took.")),
      deadline_misses_(registry.AddCounter(
          "riderless_monitor_deadline_misses_total",
          "Periods the monitor judged late or missed (deadline rule), every bicycle.")),
      worst_(registry.AddGauge("riderless_monitor_worst_level",
                               "Worst current level over every rule and bicycle.")) {}

LiveView::~LiveView() = default;

BicycleView* LiveView::Find(std::uint32_t id) {
  if (last_ != nullptr && last_->id == id) return last_;
  if (auto it = by_id_.find(id); it != by_id_.end()) return last_ = it->second.get();
  const std::size_t n = count_.load(std::memory_order_relaxed);
  if (n == kMaxBicycles) return nullptr;  // beyond what one page shows: metrics stop there
  auto v = std::make_unique<BicycleView>(registry_, id);
  BicycleView* raw = v.get();
  by_id_.emplace(id, std::move(v));
  bicycles_[n].store(raw, std::memory_order_release);
  count_.store(n + 1, std::memory_order_release);
  return last_ = raw;
}

const BicycleView* LiveView::Published(std::size_t i) const {
  return i < count_.load(std::memory_order_acquire) ? bicycles_[i].load(std::memory_order_acquire)
                                                    : nullptr;
}

void LiveView::OnState(const bus::State& s) {
  states_.Add();
  BicycleView* b = Find(s.bicycle_id);
  if (b == nullptr) return;
  b->states.Add();
  b->roll.Set(s.phi);
  b->steer.Set(s.delta);
  b->torque.Set(s.applied_torque);
  b->speed.Set(s.speed);
  b->link_lost.Set(s.link_lost ? 1 : 0);
  const double latency_s = s.command_latency_ns >= 0
                               ? static_cast<double>(s.command_latency_ns) / 1e9
                               : std::numeric_limits<double>::quiet_NaN();
  if (!std::isnan(latency_s)) b->latency.Observe(latency_s);
  std::int64_t t0 = b->t0_ns.load(std::memory_order_relaxed);
  if (t0 == std::numeric_limits<std::int64_t>::min() || s.sequence_number == 0) {
    t0 = s.sample_time_ns;  // a new plant (or a restarted one) starts the time axis again
    b->t0_ns.store(t0, std::memory_order_relaxed);
  }
  b->samples.Push({static_cast<double>(s.sample_time_ns - t0) / 1e9, s.phi, s.delta,
                   s.applied_torque, s.speed, latency_s});
}

void LiveView::OnStatus(const bus::PlantStatus& s) {
  BicycleView* b = Find(s.bicycle_id);
  if (b == nullptr) return;
  b->late.Set(static_cast<double>(s.commands_late));
  b->missing.Set(static_cast<double>(s.commands_missing));
  b->rejected.Set(static_cast<double>(s.commands_rejected));
  b->commander_changes.Set(static_cast<double>(s.commander_changes));
  b->foreign_commands.Set(static_cast<double>(s.foreign_commands));
  b->foreign_writer.Set(s.foreign_writer.view());
  b->link_errors.Set(static_cast<double>(s.link_errors));
  b->model.Set(s.model_name.view());
  b->actuator_limit.store(s.actuator_limit, std::memory_order_relaxed);
  b->commander_source = s.commander_source_id;
  if (s.commander_source_id != 0 && s.commander_source_id != b->controller_source) {
    b->controller_source = s.commander_source_id;
    b->controller.Set(std::to_string(s.commander_source_id));
  }
}

void LiveView::OnCommand(const bus::Command& c) {
  commands_.Add();
  BicycleView* b = Find(c.bicycle_id);
  if (b == nullptr) return;
  b->commands.Add();
  // As the engine does: once the plant says whose commands it applies, only those are the
  // bicycle's (a standby's or a foreign writer's are not what steers it).
  if (b->commander_source != 0 && c.source_id != b->commander_source) return;
  if (c.saturated) {
    b->saturated.Add();
    b->saturation_s.Add(period_s_);
  }
  if (c.failsafe) b->failsafe.Add();
  b->schedule.Set(c.schedule_id.view());
  if (c.source_id != b->controller_source) {
    b->controller_source = c.source_id;
    b->controller.Set(std::to_string(c.source_id));
  }
}

void LiveView::OnEvent(const Event& e) {
  BicycleView* b = Find(e.bicycle_id);
  if (b == nullptr) return;
  const std::string_view rule = RuleName(e.rule);
  const std::size_t n = b->health_count.load(std::memory_order_relaxed);
  HealthSlot* slot = nullptr;
  for (std::size_t i = 0; i < n; ++i) {
    if (b->health[i].rule == rule && b->health[i].subject == e.subject) slot = &b->health[i];
  }
  if (slot == nullptr && n < kMaxHealthSlots) {
    slot = &b->health[n];
    slot->rule = std::string(rule);
    slot->subject = e.subject;
    live::Labels l = b->labels;
    l.emplace_back("rule", slot->rule);
    l.emplace_back("subject", slot->subject);
    slot->gauge = &registry_.AddGauge("riderless_health_subject_level",
                                      "Health level of a rule for one subject (plant, "
                                      "controller, a topic, a schedule): 0 OK .. 3 STALE.",
                                      l);
    b->health_count.store(n + 1, std::memory_order_release);
  }
  if (slot == nullptr) return;
  slot->level.store(static_cast<std::uint8_t>(e.level), std::memory_order_relaxed);
  slot->gauge->Set(static_cast<double>(e.level));
  std::uint8_t worst = 0;
  for (std::size_t i = 0; i < b->health_count.load(std::memory_order_relaxed); ++i) {
    if (b->health[i].rule == rule) {
      worst = std::max(worst, b->health[i].level.load(std::memory_order_relaxed));
    }
  }
  const int r = static_cast<int>(e.rule);
  if (r >= 0 && r < kRuleCount) b->rule_level[r]->Set(worst);
}

void LiveView::OnTick(const Summary& s, Level worst) {
  deadline_misses_.Set(static_cast<double>(s.deadline_misses));
  worst_.Set(static_cast<double>(worst));
}

// ---- the live page's stream -----------------------------------------------------------

class DashboardStream final : public live::EventSource {
 public:
  DashboardStream(const LiveView& view, std::uint32_t bicycle_id)
      : view_(view), wanted_(bicycle_id) {}

  std::string Next() override {
    const BicycleView* b = Resolve();
    nlohmann::json j;
    nlohmann::json ids = nlohmann::json::array();
    const BicycleView* domain = nullptr;
    for (std::size_t i = 0; const BicycleView* x = view_.Published(i); ++i) {
      if (x->id == 0) {
        domain = x;
      } else {
        ids.push_back(x->id);
      }
    }
    j["bicycles"] = std::move(ids);
    j["bicycle"] = b != nullptr ? nlohmann::json(b->id) : nlohmann::json(nullptr);
    nlohmann::json health = nlohmann::json::array();
    if (b != nullptr) {
      buffer_.clear();
      cursor_ = b->samples.ReadSince(cursor_, buffer_, first_ ? kFirstEventSamples : kEventSamples);
      first_ = false;
      nlohmann::json samples = nlohmann::json::array();
      for (const auto& s : buffer_) samples.push_back(s);  // NaN latency → null
      j["samples"] = std::move(samples);
      j["model"] = b->model.Get();
      j["actuator_limit"] = b->actuator_limit.load(std::memory_order_relaxed);
      j["schedule"] = b->schedule.value();
      j["controller"] = b->controller.value();
      j["takeovers"] = b->commander_changes.value();
      j["foreign_commands"] = b->foreign_commands.value();
      j["foreign_writer"] = b->foreign_writer.Get();
      j["link_lost"] = b->link_lost.value() != 0;
      nlohmann::json rules = nlohmann::json::array();
      for (int r = 0; r < kRuleCount; ++r) {
        rules.push_back({{"rule", RuleName(static_cast<Rule>(r))},
                         {"level", static_cast<int>(b->rule_level[r]->value())}});
      }
      j["rules"] = std::move(rules);
      AddHealth(*b, health);
    }
    if (domain != nullptr) AddHealth(*domain, health);
    j["health"] = std::move(health);
    return j.dump();
  }

 private:
  const BicycleView* Resolve() {
    for (std::size_t i = 0; const BicycleView* x = view_.Published(i); ++i) {
      if (x->id != 0 && (wanted_ == 0 || x->id == wanted_)) {
        if (x != current_) cursor_ = 0, first_ = true;
        return current_ = x;
      }
    }
    return nullptr;
  }
  static void AddHealth(const BicycleView& b, nlohmann::json& out) {
    const std::size_t n = b.health_count.load(std::memory_order_acquire);
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back({{"rule", b.health[i].rule},
                     {"subject", b.id == 0 ? "domain: " + b.health[i].subject : b.health[i].subject},
                     {"level", b.health[i].level.load(std::memory_order_relaxed)}});
    }
  }

  const LiveView& view_;
  std::uint32_t wanted_;
  const BicycleView* current_ = nullptr;
  std::uint64_t cursor_ = 0;
  bool first_ = true;
  std::vector<Ring::Sample> buffer_;
};

std::unique_ptr<live::EventSource> LiveView::OpenStream(std::uint32_t bicycle_id) const {
  return std::make_unique<DashboardStream>(*this, bicycle_id);
}

std::unique_ptr<live::HttpServer> ServeLiveView(const live::ListenAddress& where,
                                                const live::Registry& registry,
                                                const LiveView& view) {
  auto server = std::make_unique<live::HttpServer>();
  server->Metrics(registry);
  server->Get("/", [](const live::Query&) {
    return live::HttpResponse{std::string(live::assets::kDashboardHtml),
                              "text/html; charset=utf-8"};
  });
  server->EventStream("/events", std::chrono::milliseconds(50), [&view](const live::Query& q) {
    std::uint32_t id = 0;
    if (auto it = q.find("bicycle"); it != q.end()) {
      char* end = nullptr;
      const unsigned long x = std::strtoul(it->second.c_str(), &end, 10);
      if (end != it->second.c_str() && *end == '\0' && x <= 0xFFFFFFFFul) {
        id = static_cast<std::uint32_t>(x);
      }
    }
    return view.OpenStream(id);
  });
  server->Start(where);
  return server;
}

}  // namespace riderless::monitor
