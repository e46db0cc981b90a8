// The schedule's picture (schedule_plot.h): the delay-margin panel carries the runs' measured
// latency on the margin's axis, over the speeds each run went through (issue 26, item 3).

#include "riderless/gains/schedule_plot.h"

#include <string>

#include <gtest/gtest.h>

#include "test_schedules.h"

namespace riderless::gains {
namespace {

TEST(SchedulePlot, TheMarginPanelDrawsEachRunsLatencyOverItsSpeeds) {
  const GainSchedule s = testing::SmallSchedule();
  CheckOptions o;
  o.delay_margin = true;
  o.prove = false;
  const CheckReport r = CheckSchedule(s, s.model, o);
  ASSERT_FALSE(r.delay_margin.empty());
  const std::string script =
      SchedulePlotScript(s, r, "x.svg", {{"controlled run: command latency p99 0.90 ms", 1.0, 1.7, 0.9}, {}});
  EXPECT_NE(script.find("delay margin and lost commands over v"), std::string::npos);
  EXPECT_NE(script.find("$run0 << EOD\n1 0.9\n1.7 0.9\n"), std::string::npos) << script;
  EXPECT_NE(script.find("'controlled run: command latency p99 0.90 ms'"), std::string::npos);
  EXPECT_EQ(script.find("$run1"), std::string::npos) << "a run that measured nothing is not drawn";
  // Without the margin there is no panel to draw them in.
  CheckOptions without;
  without.prove = false;
  const CheckReport plain = CheckSchedule(s, s.model, without);
  EXPECT_EQ(SchedulePlotScript(s, plain, "x.svg", {{"run", 1.0, 1.7, 0.9}}).find("$run0"), std::string::npos);
}

}  // namespace
}  // namespace riderless::gains
