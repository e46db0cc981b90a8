#include "riderless/controller/realtime_box.h"

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

namespace riderless::controller {
namespace {

struct Config {
  explicit Config(int v) : value(v) { ++alive; }
  ~Config() { --alive; }
  int value;
  static inline std::atomic<int> alive{0};
};

TEST(RealtimeBox, EmptyUntilFirstPublish) {
  RealtimeBox<Config> box;
  EXPECT_EQ(box.Acquire(), nullptr);
  box.Publish(std::make_unique<Config>(1));
  bool swapped = false;
  ASSERT_NE(box.Acquire(&swapped), nullptr);
  EXPECT_TRUE(swapped);
  EXPECT_EQ(box.current()->value, 1);
  EXPECT_EQ(box.Acquire(&swapped)->value, 1);
  EXPECT_FALSE(swapped);
}

TEST(RealtimeBox, NewestPublishWinsAndNothingLeaks) {
  {
    RealtimeBox<Config> box;
    box.Publish(std::make_unique<Config>(1));
    box.Publish(std::make_unique<Config>(2));  // supersedes 1 before the loop saw it
    EXPECT_EQ(Config::alive, 1);
    EXPECT_EQ(box.Acquire()->value, 2);
    box.Publish(std::make_unique<Config>(3));
    EXPECT_EQ(box.Acquire()->value, 3);  // 2 is parked for the loader
    EXPECT_EQ(Config::alive, 2);
    EXPECT_TRUE(box.Reclaim());
    EXPECT_EQ(Config::alive, 1);
  }
  EXPECT_EQ(Config::alive, 0);
}

TEST(RealtimeBox, SwapIsDeferredNotBlockedWhileTheLoaderHasNotReclaimed) {
  RealtimeBox<Config> box;
  box.Publish(std::make_unique<Config>(1));
  box.Acquire();
  box.Publish(std::make_unique<Config>(2));
  EXPECT_EQ(box.Acquire()->value, 2);  // 1 retired
  box.Publish(std::make_unique<Config>(3));
  bool swapped = true;
  EXPECT_EQ(box.Acquire(&swapped)->value, 2);  // retired slot full: keep 2 this period
  EXPECT_FALSE(swapped);
  box.Reclaim();
  EXPECT_EQ(box.Acquire(&swapped)->value, 3);
  EXPECT_TRUE(swapped);
}

TEST(RealtimeBox, ConcurrentPublishAndAcquireSeeOnlyWholeObjects) {
  constexpr int kPublishes = 20000;
  RealtimeBox<Config> box;
  std::atomic<bool> done{false};
  std::atomic<int> seen{0};
  std::thread loader([&] {
    for (int i = 1; i <= kPublishes; ++i) {
      box.Publish(std::make_unique<Config>(i));
      box.Reclaim();
      // Keep the two threads interleaved even on a loaded machine: never run more than a
      // few publishes ahead of what the loop has seen.
      while (seen.load() < i - 4 && !done) std::this_thread::yield();
    }
    done = true;
  });
  int last = 0;
  long acquisitions = 0;
  do {
    Config* c = box.Acquire();
    if (c == nullptr) continue;
    ASSERT_GE(c->value, last);  // never goes back to an older configuration
    last = c->value;
    seen.store(last);
    ++acquisitions;
  } while (!done);
  loader.join();
  box.Reclaim();
  ASSERT_NE(box.Acquire(), nullptr);
  EXPECT_EQ(box.current()->value, kPublishes);  // the newest always gets through
  EXPECT_GT(acquisitions, 0);
  EXPECT_LE(Config::alive, 2);  // current, plus at most one parked: nothing piles up
}

}  // namespace
}  // namespace riderless::controller
