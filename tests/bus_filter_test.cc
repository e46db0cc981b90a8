// A reader for one bicycle (bus::ReaderFilter) gets that bicycle's samples and no other's,
// whichever vendor wrote them and whichever reads: Cyclone's topic filter and Fast DDS's
// content-filtered topic (with Fast DDS writers filtering for Fast DDS readers) on the wire
// between real participants of both vendors.

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "pairings.h"
#include "riderless/bus/bus.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

bus::BusOptions Options(const char* middleware, int domain) {
  bus::BusOptions o;
  o.middleware = bus::ParseMiddleware(middleware);
  o.domain_id = domain;
  return o;
}

// Both ends matched: a writer can see its reader before the reader sees it (Fast DDS →
// Cyclone DDS discovery is the slower way round), and samples sent before are lost.
template <typename W, typename... R>
::testing::AssertionResult WaitForMatch(W& writer, int readers, R&... reader) {
  return WaitUntil(
      [&] {
        return writer.Status().matched_readers >= readers &&
               ((reader.Status().matched_writers >= 1) && ...);
      },
      15s, "the writer and its " + std::to_string(readers) + " reader(s) never matched both ways");
}

class BusFilter : public ::testing::TestWithParam<Pairing> {};

TEST_P(BusFilter, AReaderForOneBicycleGetsAllOfItsSamplesAndNoOther) {
  const Pairing p = GetParam();
  const int domain = kDomainBusFilter + p.index;
  auto writing = bus::CreateParticipant(Options(p.first, domain));
  auto reading = bus::CreateParticipant(Options(p.second, domain));
  auto all = reading->CreateReader<bus::Health>();
  auto seven = reading->CreateReader<bus::Health>({7});
  auto writer = writing->CreateWriter<bus::Health>();
  ASSERT_TRUE(WaitForMatch(*writer, 2, *all, *seven));

  // Reliable and keyed (keep-last 32 per bicycle): every sample arrives.
  for (int i = 0; i < 10; ++i) {
    for (std::uint32_t id : {6u, 7u, 8u}) {
      bus::Health h;
      h.bicycle_id = id;
      h.value = i;
      h.rule = "roll";
      ASSERT_TRUE(writer->Write(h));
    }
  }
  int got_all = 0, got_seven = 0, foreign = 0;
  bus::Health h;
  const auto end = Clock::now() + 15s;
  while ((got_all < 30 || got_seven < 10) && Clock::now() < end) {
    (void)all->Wait(20ms);  // the Takes count what came
    while (all->Take(h)) ++got_all;
    while (seven->Take(h)) {
      ++got_seven;
      if (h.bicycle_id != 7) ++foreign;
    }
  }
  // A little longer: nothing more may come through the filter.
  // Not synchronisation: the window for a sample the filter should have stopped (none is marked).
  std::this_thread::sleep_for(200ms);
  while (seven->Take(h)) {
    ++got_seven;
    if (h.bicycle_id != 7) ++foreign;
  }
  EXPECT_EQ(got_all, 30);
  EXPECT_EQ(got_seven, 10);
  EXPECT_EQ(foreign, 0);
}

TEST_P(BusFilter, TheStateStreamOfOneBicycleReachesItsReaderOnly) {
  // The real-time path: best-effort states of two bicycles interleaved; the filtered reader
  // sees bicycle 2's stream and never bicycle 1's.
  const Pairing p = GetParam();
  const int domain = kDomainBusFilter + p.index;
  auto writing = bus::CreateParticipant(Options(p.first, domain));
  auto reading = bus::CreateParticipant(Options(p.second, domain));
  auto two = reading->CreateReader<bus::State>({2});
  auto writer = writing->CreateWriter<bus::State>();
  ASSERT_TRUE(WaitForMatch(*writer, 1, *two));
  int own = 0, foreign = 0;
  bus::State s;
  for (std::uint64_t k = 0; k < 200; ++k) {
    for (std::uint32_t id : {1u, 2u}) {
      s.bicycle_id = id;
      s.sequence_number = k;
      EXPECT_TRUE(writer->Write(s));
    }
    std::this_thread::sleep_for(1ms);  // not synchronisation: the stream's pace, 1 kHz
    while (two->Take(s)) (s.bicycle_id == 2 ? own : foreign)++;
  }
  // Best effort: what is still on its way comes, what was lost never does.
  EXPECT_TRUE(WaitUntil(
      [&] {
        while (two->Take(s)) (s.bicycle_id == 2 ? own : foreign)++;
        return own > 100;
      },
      10s, "bicycle 2's reader never had more than 100 of its 200 states"))
      << "it had " << own;
  // Not synchronisation: the window for a state of bicycle 1 still on its way (none is marked).
  std::this_thread::sleep_for(100ms);
  while (two->Take(s)) (s.bicycle_id == 2 ? own : foreign)++;
  EXPECT_EQ(foreign, 0);
}

// A controller's and a plant's readers request no deadline (ReaderFilter::request_deadline):
// they match a writer that offers the topic's, take its samples, and count no missed deadline
// when it stops, where a reader that requests it (the monitor's) counts them.
class BusDeadline : public ::testing::TestWithParam<Pairing> {};

TEST_P(BusDeadline, AReaderThatRequestsNoDeadlineMatchesTheOfferAndCountsNoMiss) {
  const Pairing p = GetParam();
  const int domain = kDomainBusNoDeadline + p.index;
  auto writing = bus::CreateParticipant(Options(p.first, domain));
  auto reading = bus::CreateParticipant(Options(p.second, domain));
  auto counting = reading->CreateReader<bus::State>({3});
  auto timeless = reading->CreateReader<bus::State>({.bicycle_id = 3, .request_deadline = false});
  auto writer = writing->CreateWriter<bus::State>();
  ASSERT_TRUE(WaitForMatch(*writer, 2, *counting, *timeless));
  bus::State s;
  s.bicycle_id = 3;
  int taken = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    s.sequence_number = k;
    EXPECT_TRUE(writer->Write(s));
    std::this_thread::sleep_for(2ms);  // not synchronisation: the stream's pace, within the deadline
    while (timeless->Take(s)) ++taken;
  }
  // The writer falls silent: the reader that requests its 10 ms deadline counts three misses,
  // 30 ms and more of silence in which the other would have counted too.
  EXPECT_TRUE(WaitUntil([&] { return counting->Status().requested_deadline_missed >= 3; }, 5s,
                        "the reader that requests the deadline never counted three misses"));
  EXPECT_TRUE(WaitUntil(
      [&] {
        while (timeless->Take(s)) ++taken;
        return taken > 10;
      },
      5s, "the reader without a deadline took at most 10 of the 20 states"));
  EXPECT_EQ(timeless->Status().requested_deadline_missed, 0u);
  EXPECT_EQ(timeless->Status().matched_writers, 1);
}

INSTANTIATE_TEST_SUITE_P(Pairings, BusDeadline, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "writer_", "reader_");
});
INSTANTIATE_TEST_SUITE_P(Pairings, BusFilter, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "writer_", "reader_");
});

}  // namespace
}  // namespace riderless::testing
