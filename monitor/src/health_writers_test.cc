#include "health_writers.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace riderless::monitor {
namespace {

// A writer that remembers what went through it, standing for one partition's DDS writer.
class Recorded final : public bus::Writer<bus::Health> {
 public:
  explicit Recorded(std::vector<std::pair<std::uint32_t, std::uint32_t>>& log, std::uint32_t partition)
      : log_(log), partition_(partition) {}
  bool Write(const bus::Health& h) override {
    log_.emplace_back(partition_, h.bicycle_id);
    return true;
  }
  bus::WriterStatus Status() override { return {}; }

 private:
  std::vector<std::pair<std::uint32_t, std::uint32_t>>& log_;
  std::uint32_t partition_;
};

struct Fixture {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> written;  // (writer's bicycle, sample's)
  std::vector<std::uint32_t> made;
  int refusals = 0;
  HealthWriters::Factory Make(std::uint32_t refuse = 0) {
    return [this, refuse](std::uint32_t id) -> std::unique_ptr<bus::Writer<bus::Health>> {
      if (refuse != 0 && id == refuse) {
        ++refusals;
        throw bus::BusError("not allowed by security");
      }
      made.push_back(id);
      return std::make_unique<Recorded>(written, id);
    };
  }
};

bus::Health Of(std::uint32_t bicycle) {
  bus::Health h{};
  h.bicycle_id = bicycle;
  return h;
}

TEST(HealthWriters, AMonitorOfEveryBicycleWritesEachInItsOwnPartition) {
  Fixture f;
  HealthWriters w(f.Make(), /*one_writer=*/false, /*watched=*/0);
  EXPECT_EQ(f.made, std::vector<std::uint32_t>{0}) << "the watched one's from the start";
  for (const std::uint32_t id : {7u, 3u, 7u, 0u}) EXPECT_TRUE(w.Write(Of(id)));
  EXPECT_EQ(f.made, (std::vector<std::uint32_t>{0, 7, 3}));
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected = {{7, 7}, {3, 3}, {7, 7}, {0, 0}};
  EXPECT_EQ(f.written, expected);
  EXPECT_EQ(w.writers(), 3u);
  EXPECT_EQ(w.overflowed(), 0u);
}

TEST(HealthWriters, OneWriterCarriesEveryBicycleWhenAsked) {
  Fixture f;
  HealthWriters w(f.Make(), /*one_writer=*/true, /*watched=*/5);
  for (const std::uint32_t id : {5u, 6u}) EXPECT_TRUE(w.Write(Of(id)));
  EXPECT_EQ(f.made, std::vector<std::uint32_t>{5});
  const std::vector<std::pair<std::uint32_t, std::uint32_t>> expected = {{5, 5}, {5, 6}};
  EXPECT_EQ(f.written, expected);
}

// Bicycle ids come from the bus, which anyone may write to: writers stop at the limit and the
// rest go through the watched one's, counted; a refused writer likewise.
TEST(HealthWriters, HostileIdsDoNotMakeWritersWithoutBound) {
  Fixture f;
  HealthWriters w(f.Make(/*refuse=*/99999), false, 0);
  EXPECT_TRUE(w.Write(Of(99999)));
  EXPECT_TRUE(w.Write(Of(99999)));
  EXPECT_EQ(w.overflowed(), 2u);
  EXPECT_EQ(f.refusals, 1) << "a refused bicycle is not asked for again";
  for (std::uint32_t id = 1; id <= 1000; ++id) EXPECT_TRUE(w.Write(Of(id)));
  EXPECT_EQ(w.writers(), HealthWriters::kMaxWriters);
  EXPECT_EQ(w.overflowed(), 2u + 1000u - (HealthWriters::kMaxWriters - 1));
  EXPECT_EQ(f.written.back(), (std::pair<std::uint32_t, std::uint32_t>{0, 1000}));
}

}  // namespace
}  // namespace riderless::monitor
