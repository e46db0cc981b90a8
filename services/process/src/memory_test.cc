// glibc's malloc thresholds and a receive buffer that rolls over as Cyclone DDS's does: a new
// buffer allocated when the current one fills, the old one freed after (process/memory.h).

#include "riderless/process/memory.h"

#include <malloc.h>

#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <utility>

#include <gtest/gtest.h>

namespace riderless::process {
namespace {

constexpr std::size_t kBuffer = 1 << 20;  // Cyclone's default receive buffer
constexpr int kRollovers = 4;

void* Use(void* p) {
  asm volatile("" : : "r"(p) : "memory");  // the allocation is not elided
  return p;
}

struct Figures {
  std::size_t mapped_blocks;  // blocks with a mapping of their own
  std::size_t arena_bytes;    // what the arenas hold from the system, every arena
};

Figures Now() {
  const struct mallinfo2 m = mallinfo2();
  return {m.hblks, m.arena};
}

// Rolls a buffer over kRollovers times on a thread of its own (a receive thread's arena) and
// returns the figures with the last buffer still held, against those before the first.
std::pair<Figures, Figures> RollOver() {
  std::pair<Figures, Figures> out;
  std::thread t([&] {
    void* current = Use(std::malloc(kBuffer));
    out.first = Now();
    for (int i = 0; i < kRollovers; ++i) {
      void* next = Use(std::malloc(kBuffer));  // the current one is full
      std::free(current);                      // its last message released
      current = next;
    }
    out.second = Now();
    std::free(current);
  });
  t.join();
  return out;
}

// Each case in a process of its own, as glibc starts one: a free buffer another case left in
// an arena would serve the next allocation whatever the thresholds (they only decide how the
// arena grows).
class MallocThresholds : public ::testing::Test {
 protected:
  void SetUp() override { GTEST_FLAG_SET(death_test_style, "threadsafe"); }
};

// Exits 0 when the figures are as `pinned` says they must be, else 1 with them on stderr.
[[noreturn]] void CheckRollOver(bool pinned) {
  if (pinned && !PinMallocThresholds()) std::exit(2);
  const auto [before, after] = RollOver();
  const Figures end = Now();
  bool ok;
  if (pinned) {
    // Every buffer had a mapping of its own and gave it back at free; the arena held none.
    ok = after.mapped_blocks == before.mapped_blocks && end.mapped_blocks + 1 == before.mapped_blocks &&
         after.arena_bytes < before.arena_bytes + kBuffer / 4;
  } else {
    // The first buffer had a mapping; its free raised the threshold above its size, and the
    // buffers after it came from the thread's arena, which holds about two of them now.
    ok = after.mapped_blocks + 1 == before.mapped_blocks &&
         after.arena_bytes >= before.arena_bytes + kBuffer;
  }
  std::fprintf(stderr, "mapped blocks %zu -> %zu -> %zu, arena bytes %zu -> %zu\n",
               before.mapped_blocks, after.mapped_blocks, end.mapped_blocks, before.arena_bytes,
               after.arena_bytes);
  std::exit(ok ? 0 : 1);
}

TEST_F(MallocThresholds, LeftDynamicAFreedBufferMovesIntoTheArenaAndStays) {
  EXPECT_EXIT(CheckRollOver(false), ::testing::ExitedWithCode(0), "");
}

TEST_F(MallocThresholds, PinnedEveryBufferIsAMappingOfItsOwnGivenBackAtFree) {
  EXPECT_EXIT(CheckRollOver(true), ::testing::ExitedWithCode(0), "");
}

TEST_F(MallocThresholds, ABlockBelowTheThresholdStaysInTheArena) {
  ASSERT_TRUE(PinMallocThresholds());
  const Figures before = Now();
  void* p = Use(std::malloc(kMallocThresholdBytes / 2));
  EXPECT_EQ(Now().mapped_blocks, before.mapped_blocks);
  std::free(p);
}

}  // namespace
}  // namespace riderless::process
