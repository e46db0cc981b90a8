// The monitor's own cost per sample: the engine fed one bicycle's state and command stream,
// and many bicycles interleaved as a fleet on one domain would be.

#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "riderless/monitor/engine.h"

namespace riderless::monitor {
namespace {

constexpr std::int64_t kPeriod = 10'000'000;

struct Fleet {
  explicit Fleet(int n)
      : engine(MonitorConfig{}, 0, n == 1 ? std::optional<std::uint32_t>(1) : std::nullopt),
        states(static_cast<std::size_t>(n)),
        commands(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      auto& s = states[static_cast<std::size_t>(i)];
      s.bicycle_id = static_cast<std::uint32_t>(i + 1);
      s.source_id = 100 + static_cast<std::uint32_t>(i);
      s.phi = 0.01;
      s.command_latency_ns = 150'000;
      auto& c = commands[static_cast<std::size_t>(i)];
      c.bicycle_id = s.bicycle_id;
      c.source_id = 5000 + static_cast<std::uint32_t>(i);
      c.compute_time_ns = 10'000;
      c.schedule_id = "paper-prototype";
    }
  }
  /// One period of every bicycle: a state and a command each, then a tick.
  void Period() {
    now += kPeriod;
    for (std::size_t i = 0; i < states.size(); ++i) {
      auto& s = states[i];
      s.sequence_number = seq;
      s.sample_time_ns = now + 17;
      s.phi = (seq % 100 == 0) ? 0.02 : 0.01;
      engine.OnState(s, now + 50'000);
      commands[i].state_sequence_number = seq;
      commands[i].saturated = seq % 50 == 0;
      engine.OnCommand(commands[i], now + 200'000);
    }
    ++seq;
    engine.Tick(now + 300'000);
    engine.TakeEvents(sink);
    sink.clear();
  }
  Engine engine;
  std::vector<bus::State> states;
  std::vector<bus::Command> commands;
  std::vector<Event> sink;
  std::int64_t now = 0;
  std::uint64_t seq = 0;
};

// Per period of N bicycles; items = samples (2 per bicycle per period: a state and a command).
void BM_EnginePeriod(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  Fleet fleet(n);
  for (int i = 0; i < 200; ++i) fleet.Period();  // warm: windows full, schedule announced
  for (auto _ : st) fleet.Period();
  st.SetItemsProcessed(st.iterations() * 2 * n);
  st.counters["ns_per_sample"] = benchmark::Counter(
      static_cast<double>(st.iterations() * 2 * n), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  st.counters["bicycles"] = n;
}
BENCHMARK(BM_EnginePeriod)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_OnStateOnly(benchmark::State& st) {
  Fleet fleet(1);
  for (int i = 0; i < 200; ++i) fleet.Period();
  auto s = fleet.states[0];
  std::int64_t now = fleet.now;
  for (auto _ : st) {
    now += kPeriod;
    s.sequence_number++;
    s.sample_time_ns = now;
    fleet.engine.OnState(s, now);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_OnStateOnly);

void BM_OnCommandOnly(benchmark::State& st) {
  Fleet fleet(1);
  for (int i = 0; i < 200; ++i) fleet.Period();
  auto c = fleet.commands[0];
  std::int64_t now = fleet.now;
  for (auto _ : st) {
    now += kPeriod;
    c.state_sequence_number++;
    fleet.engine.OnCommand(c, now);
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_OnCommandOnly);

}  // namespace
}  // namespace riderless::monitor
