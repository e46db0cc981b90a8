// The bus topic rule, through the engine on synthetic streams and on its own.

#include "rules/bus_topic.h"

#include "rules/rule_sim.h"

namespace riderless::monitor {
namespace {

TEST(MonitorBusTopic, ABusWriterGoneBeforeTheRunEndedIsNews) {
  Sim sim;
  sim.Steps(20, P{});
  monitor::ReaderCounters matched, gone;
  matched.matched_writers = 1;
  sim.engine().OnReaderStatus("riderless/state", matched, sim.now());
  sim.engine().OnReaderStatus("riderless/state", gone, sim.now());
  EXPECT_EQ(sim.engine().CurrentWorst(), L::kWarn);
}

TEST(MonitorBusTopic, OnItsOwnAGoneWriterIsNoNewsOnceEveryRunEnded) {
  MonitorConfig c;
  Recorder out;
  BusTopicRule rule("riderless/state", c, out);
  ReaderCounters matched, gone;
  matched.matched_writers = 1;
  rule.OnReaderStatus(matched, false, 0);
  rule.OnReaderStatus(gone, true, 1);
  EXPECT_EQ(rule.Worst(), L::kOk);
  rule.OnReaderStatus(gone, false, 2);
  EXPECT_EQ(rule.Worst(), L::kWarn);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].subject, "bus/riderless/state");
  EXPECT_EQ(out.events[0].bicycle_id, 0u);
}

}  // namespace
}  // namespace riderless::monitor
