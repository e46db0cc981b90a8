#pragma once

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Liveness of one bicycle's publishers and of the loop:
///  - "plant", "controller": silence (WARN, then STALE), never heard after the start-up
///    grace (STALE), a restart (WARN for restart_hold), a second publisher (ERROR); an
///    orderly end of the plant's run (run_ended) makes silence no fault until a new run;
///  - "controller-input": the controller in failsafe (ERROR).
///
/// It is also the gate of every sample: ObserveState/ObserveCommand tell the engine how a
/// sample arrived (a second publisher's samples go to no other rule) and keep
/// BicycleFacts' sources current.
class LivenessRule final : public BicycleRule {
 public:
  /// `since_ns`: when this bicycle's publishers are expected from (grace counts from it).
  LivenessRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out,
               std::int64_t since_ns);

  Arrival ObserveState(const bus::State& s, std::int64_t now_ns);
  Arrival ObserveCommand(const bus::Command& c, std::int64_t now_ns);

  /// The end of a run (run_ended), after the other rules saw the state.
  void OnState(const bus::State& s, Arrival arrival, std::int64_t now_ns) override;
  void OnCommand(const bus::Command& c, std::int64_t now_ns) override;
  void Tick(std::int64_t now_ns) override;
  const Channel* Find(std::string_view subject) const override;
  Level Worst() const override;

  /// Who publishes one topic for one bicycle: the current source, the last other one heard,
  /// and restarts.
  struct Stream {
    bool seen = false;
    std::uint32_t source = 0;
    std::int64_t since_ns = 0;  ///< expected from (monitor start or bicycle first seen)
    std::int64_t last_ns = 0;
    std::uint64_t last_seq = 0;
    bool has_seq = false;
    std::uint32_t other = 0;
    std::int64_t other_last_ns = 0;
    std::int64_t restart_ns = 0;
    std::uint32_t restart_from = 0;
    bool restart_by_sequence = false;
    std::uint64_t restarts = 0;
    std::int64_t restart_reported_ns = 0;
    Channel channel;

    explicit Stream(std::int64_t since);
    /// `seq` is only checked for a sequence restart when has_sequence.
    Arrival Observe(std::uint32_t src, bool has_sequence, std::uint64_t seq, std::int64_t now,
                    std::int64_t second_window_ns);

   private:
    void Heard(std::uint32_t src, bool has_sequence, std::uint64_t seq, std::int64_t now);
    void Restarted(std::uint32_t from, bool by_sequence, std::int64_t now);
  };

 private:
  std::int64_t SecondWindow() const;
  void ReportRestart(Stream& st, const char* who, std::int64_t now);
  void Update(Stream& st, const char* who, std::int64_t now);

  Stream plant_, controller_;
  Channel failsafe_;
  std::int64_t failsafe_last_ns_;
};

}  // namespace riderless::monitor
