// DDS partitions between real participants of both vendors (issue 28, docs/fleet.md): a writer
// in one literal partition reaches a reader in the same name and a reader with a pattern that
// matches it, never a reader in another name or in the default partition, whichever vendor
// writes and whichever reads; and the bus refuses what the vendors disagree on. The fleet's
// mechanism rests on these facts, read in the vendors' sources, checked here on the wire.

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "pairings.h"
#include "riderless/bus/bus.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

bus::BusOptions Options(const char* middleware, int domain) {
  bus::BusOptions o;
  o.middleware = bus::ParseMiddleware(middleware);
  o.domain_id = domain;
  return o;
}

bus::ReaderFilter In(const char* partition) {
  bus::ReaderFilter f;
  f.partition = partition;
  return f;
}

class BusPartition : public ::testing::TestWithParam<Pairing> {};

TEST_P(BusPartition, AWriterReachesItsPartitionAndItsPatternOnly) {
  const Pairing p = GetParam();
  const int domain = kDomainBusPartition + p.index;
  auto writing = bus::CreateParticipant(Options(p.first, domain));
  auto reading = bus::CreateParticipant(Options(p.second, domain));
  auto same = reading->CreateReader<bus::Health>(In("riderless/bicycle/7"));
  auto fleet = reading->CreateReader<bus::Health>(In("riderless/bicycle/*"));
  auto one_char = reading->CreateReader<bus::Health>(In("riderless/bicycle/?"));
  auto other = reading->CreateReader<bus::Health>(In("riderless/bicycle/8"));
  auto other_pattern = reading->CreateReader<bus::Health>(In("riderless/fleet/*"));
  auto plain = reading->CreateReader<bus::Health>();
  bus::WriterOptions wo;
  wo.partition = "riderless/bicycle/7";
  auto writer = writing->CreateWriter<bus::Health>(wo);
  // A reader in the default partition: the control, that the writer's partition is what
  // keeps the others out (a plain writer beside it reaches the plain reader).
  auto plain_writer = writing->CreateWriter<bus::Health>();
  ASSERT_TRUE(WaitUntil(
      [&] {
        return writer->Status().matched_readers >= 3 && same->Status().matched_writers >= 1 &&
               fleet->Status().matched_writers >= 1 && one_char->Status().matched_writers >= 1 &&
               plain->Status().matched_writers >= 1 && plain_writer->Status().matched_readers >= 1;
      },
      15s, "the partitioned writer and its three readers, the plain pair, never matched"));
  for (int i = 0; i < 10; ++i) {
    bus::Health h;
    h.bicycle_id = 7;
    h.value = i;
    h.rule = "roll";
    ASSERT_TRUE(writer->Write(h));
  }
  bus::Health h;
  int got_same = 0, got_fleet = 0, got_one_char = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        while (same->Take(h)) ++got_same;
        while (fleet->Take(h)) ++got_fleet;
        while (one_char->Take(h)) ++got_one_char;
        return got_same == 10 && got_fleet == 10 && got_one_char == 10;
      },
      15s, "the matching readers did not each get the 10 samples"))
      << got_same << " " << got_fleet << " " << got_one_char;
  h.bicycle_id = 0;
  ASSERT_TRUE(plain_writer->Write(h));
  ASSERT_TRUE(WaitUntil([&] { return plain->Take(h); }, 15s, "the plain reader got nothing"));
  // By now the plain pair has carried one sample and the matching readers all ten.
  // Not synchronisation: the window for a sample the partitions should have kept out (none is marked).
  std::this_thread::sleep_for(200ms);
  EXPECT_FALSE(other->Take(h));
  EXPECT_FALSE(other_pattern->Take(h));
  EXPECT_FALSE(plain->Take(h));  // the plain writer's one sample was taken above
  EXPECT_FALSE(fleet->Take(h));  // nor did the plain writer's sample reach a pattern
  EXPECT_FALSE(one_char->Take(h));
  EXPECT_FALSE(same->Take(h));
  EXPECT_EQ(other->Status().matched_writers, 0);
  EXPECT_EQ(other_pattern->Status().matched_writers, 0);
  EXPECT_EQ(plain->Status().matched_writers, 1);  // the plain writer only
  EXPECT_EQ(writer->Status().matched_readers, 3);
}

TEST(BusPartitionNames, WhatTheVendorsDisagreeOnIsRefused) {
  for (const char* ok : {"", "riderless/bicycle/7", "a"}) {
    EXPECT_NO_THROW(bus::ValidatePartition(ok, true)) << ok;
    EXPECT_NO_THROW(bus::ValidatePartition(ok, false)) << ok;
  }
  EXPECT_NO_THROW(bus::ValidatePartition("riderless/bicycle/*", false));
  EXPECT_NO_THROW(bus::ValidatePartition("riderless/bicycle/?", false));
  for (const char* pattern : {"riderless/bicycle/*", "riderless/bicycle/?"}) {
    try {
      bus::ValidatePartition(pattern, true);
      ADD_FAILURE() << pattern << " accepted for a writer";
    } catch (const bus::BusError& e) {
      EXPECT_NE(std::string(e.what()).find("one literal name"), std::string::npos) << e.what();
    }
  }
  for (const char* bad : {"riderless/bicycle/[78]", "a\\b", "with space", "tab\there"}) {
    EXPECT_THROW(bus::ValidatePartition(bad, false), bus::BusError) << bad;
    EXPECT_THROW(bus::ValidatePartition(bad, true), bus::BusError) << bad;
  }
  EXPECT_THROW(bus::ValidatePartition(std::string(129, 'a'), false), bus::BusError);
  // Stars alone match the default partition on Cyclone DDS and not on Fast DDS.
  EXPECT_THROW(bus::ValidatePartition("*", false), bus::BusError);
  EXPECT_THROW(bus::ValidatePartition("**", false), bus::BusError);
  // A byte outside printable ASCII is named, not echoed (the message stays valid text).
  try {
    bus::ValidatePartition("riderless/\xff", false);
    ADD_FAILURE() << "a byte 0xff accepted";
  } catch (const bus::BusError& e) {
    EXPECT_NE(std::string(e.what()).find("\\xff"), std::string::npos) << e.what();
  }
  // And the participants refuse them before any entity is made, on both vendors.
  for (const char* vendor : {"cyclonedds", "fastdds"}) {
    auto participant = bus::CreateParticipant(Options(vendor, kDomainBusPartition + 4));
    bus::WriterOptions wo;
    wo.partition = "riderless/bicycle/*";
    EXPECT_THROW(participant->CreateWriter<bus::Health>(wo), bus::BusError) << vendor;
    EXPECT_THROW(participant->CreateReader<bus::Health>(In("riderless/[ab]")), bus::BusError) << vendor;
  }
}

// Partitions::kPerBicycle (--partitions bicycle): each endpoint goes where its bicycle says,
// the readers of all bicycles to the fleet's pattern; a writer for no bicycle is refused, not
// left in the default partition where nothing of the fleet would hear it. Off, nothing moves.
TEST(BusPartitionNames, PerBicycleModePutsEachEndpointInItsBicyclesPartition) {
  using bus::Partitions;
  EXPECT_EQ(bus::BicyclePartition(7), "riderless/bicycle/7");
  EXPECT_EQ(bus::PartitionedWriter(Partitions::kPerBicycle, {.bicycle_id = 7}).partition,
            "riderless/bicycle/7");
  EXPECT_EQ(bus::PartitionedWriter(Partitions::kPerBicycle, {.bicycle_id = 0}).partition,
            "riderless/bicycle/0");  // a monitor's Health for the whole domain
  EXPECT_EQ(bus::PartitionedReader(Partitions::kPerBicycle, {.bicycle_id = 7}).partition,
            "riderless/bicycle/7");
  EXPECT_EQ(bus::PartitionedReader(Partitions::kPerBicycle, {}).partition, bus::kFleetPartition);
  EXPECT_EQ(bus::PartitionedReader(Partitions::kPerBicycle, In("mine")).partition, "mine");
  EXPECT_THROW(bus::PartitionedWriter(Partitions::kPerBicycle, {}), bus::BusError);
  EXPECT_EQ(bus::PartitionedWriter(Partitions::kDefault, {.bicycle_id = 7}).partition, "");
  EXPECT_EQ(bus::PartitionedReader(Partitions::kDefault, {.bicycle_id = 7}).partition, "");
  // Through a participant: bicycle 7's writer reaches bicycle 7's reader and the fleet's, not
  // bicycle 8's, and a plain participant's default-partition reader hears nothing of it.
  for (const char* vendor : {"cyclonedds", "fastdds"}) {
    bus::BusOptions o = Options(vendor, kDomainBusPartition + 4);
    o.partitions = Partitions::kPerBicycle;
    auto fleet = bus::CreateParticipant(o);
    auto plain = bus::CreateParticipant(Options(vendor, kDomainBusPartition + 4));
    EXPECT_THROW(fleet->CreateWriter<bus::Health>(), bus::BusError) << vendor;
    auto writer = fleet->CreateWriter<bus::Health>({.bicycle_id = 7});
    auto seven = fleet->CreateReader<bus::Health>({.bicycle_id = 7});
    auto eight = fleet->CreateReader<bus::Health>({.bicycle_id = 8});
    auto all = fleet->CreateReader<bus::Health>();
    auto outside = plain->CreateReader<bus::Health>();
    EXPECT_TRUE(WaitUntil([&] { return writer->Status().matched_readers >= 2; }, 20s,
                          "bicycle 7's writer never matched its two readers", 20ms))
        << vendor;
    std::this_thread::sleep_for(500ms);  // not synchronisation: time for a wrong match to show
    EXPECT_EQ(writer->Status().matched_readers, 2) << vendor;
    EXPECT_EQ(eight->Status().matched_writers, 0) << vendor;
    EXPECT_EQ(outside->Status().matched_writers, 0) << vendor;
  }
}

INSTANTIATE_TEST_SUITE_P(Pairings, BusPartition, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "writer_", "reader_");
});

}  // namespace
}  // namespace riderless::testing
