#include <gtest/gtest.h>

#include "riderless/bus/bus.h"

namespace riderless::bus {
namespace {

TEST(ReaderHistoryDepth, TheTopicsUnlessAReaderAsksForMore) {
  EXPECT_EQ(ReaderHistoryDepth(Topic<State>::kSpec.qos, {}), 1);
  EXPECT_EQ(ReaderHistoryDepth(Topic<Command>::kSpec.qos, {}), 16);
  ReaderFilter deep;
  deep.history_depth = 10;
  EXPECT_EQ(ReaderHistoryDepth(Topic<State>::kSpec.qos, deep), 10);
  deep.history_depth = kMaxReaderHistoryDepth;
  EXPECT_EQ(ReaderHistoryDepth(Topic<State>::kSpec.qos, deep), kMaxReaderHistoryDepth);
}

// Out of range would overflow the instance limit's product (kMaxReaderInstances x depth); a
// bounded topic's readers are bounded by sample count, which a deeper history would undo.
TEST(ReaderHistoryDepth, OutOfRangeOrOnABoundedTopicIsRefused) {
  for (const std::int32_t bad : {-1, kMaxReaderHistoryDepth + 1, 1 << 24}) {
    ReaderFilter f;
    f.history_depth = bad;
    EXPECT_THROW(ReaderHistoryDepth(Topic<State>::kSpec.qos, f), BusError) << bad;
  }
  ReaderFilter f;
  f.history_depth = 2;
  EXPECT_THROW(ReaderHistoryDepth(Topic<GainSchedule>::kSpec.qos, f), BusError);
}

}  // namespace
}  // namespace riderless::bus
