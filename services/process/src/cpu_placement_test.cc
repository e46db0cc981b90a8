#include "riderless/process/cpu_placement.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace riderless::process {
namespace {

using Cpus = std::vector<int>;

TEST(CpuPlacement, AnyLeavesEveryBicycleWhereTheParentMayRun) {
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kAny, 1, {0, 1}), Cpus{});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kAny, 7, {}), Cpus{});
}

TEST(CpuPlacement, BicycleGoesRoundTheUsableCpusInTurn) {
  const Cpus usable = {2, 3, 5};  // a cpuset with gaps: the placement uses what it was given
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 1, usable), Cpus{2});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 2, usable), Cpus{3});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 3, usable), Cpus{5});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 4, usable), Cpus{2});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 12, {0}), Cpus{0});
  EXPECT_THROW(CpusOfBicycle(CpuPlacement::kBicycle, 1, {}), std::invalid_argument);
}

TEST(CpuPlacement, FirstAloneKeepsTheLastCpuForBicycleOne) {
  const Cpus usable = {0, 1, 2};
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, 1, usable), Cpus{2});
  for (int id = 2; id <= 12; ++id) {
    const auto cpus = CpusOfBicycle(CpuPlacement::kFirstAlone, id, usable);
    ASSERT_EQ(cpus.size(), 1u);
    EXPECT_NE(cpus[0], 2) << "bicycle " << id << " shares bicycle 1's CPU";
  }
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, 2, usable), Cpus{0});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, 3, usable), Cpus{1});
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, 4, usable), Cpus{0});
  // Two CPUs, as on the test machine: bicycle 1 on the second, all the others on the first.
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, 1, {0, 1}), Cpus{1});
  for (int id = 2; id <= 12; ++id) EXPECT_EQ(CpusOfBicycle(CpuPlacement::kFirstAlone, id, {0, 1}), Cpus{0});
  try {
    CpusOfBicycle(CpuPlacement::kFirstAlone, 1, {0});
    FAIL() << "one CPU cannot keep bicycle 1 alone";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("needs two usable CPUs, this process has 1"), std::string::npos) << e.what();
  }
}

TEST(CpuPlacement, NamesReadBackAndAnUnknownOneIsRefusedWithTheChoices) {
  for (const auto p : {CpuPlacement::kAny, CpuPlacement::kBicycle, CpuPlacement::kFirstAlone}) {
    EXPECT_EQ(ParseCpuPlacement(ToString(p)), p);
  }
  try {
    ParseCpuPlacement("core");
    FAIL() << "no such placement";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'core': any, bicycle or first-alone"), std::string::npos) << e.what();
  }
}

TEST(CpuPlacement, ThisThreadMayRunSomewhere) {
  const auto cpus = AllowedCpus();
  ASSERT_FALSE(cpus.empty());
  for (std::size_t i = 1; i < cpus.size(); ++i) EXPECT_LT(cpus[i - 1], cpus[i]);
  // A launcher's default set is the one found first, and places from it.
  EXPECT_EQ(CpusAtStart(), cpus);
  EXPECT_EQ(CpusOfBicycle(CpuPlacement::kBicycle, 1), Cpus{cpus[0]});
}

}  // namespace
}  // namespace riderless::process
