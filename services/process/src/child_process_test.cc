#include "riderless/process/child_process.h"

#include <sched.h>

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

#include "riderless/process/cpu_placement.h"

namespace riderless::process {
namespace {

using namespace std::chrono_literals;

// The CPUs the kernel lets the child's own shell run on, as it reports them.
std::string CpusOfChild(const std::vector<int>& cpus) {
  ChildProcess child({"/bin/sh", "-c", "grep Cpus_allowed_list /proc/self/status"}, {},
                     ChildProcess::Stderr::kCapture, cpus);
  EXPECT_EQ(child.Wait(10s), 0) << child.Describe();
  return child.Stdout();
}

TEST(ChildProcess, StartsOnTheCpusItIsGivenAndGivesTheCallerItsOwnBack) {
  const auto before = AllowedCpus();
  ASSERT_FALSE(before.empty());
  const int last = before.back();
  EXPECT_EQ(CpusOfChild({last}), "Cpus_allowed_list:\t" + std::to_string(last) + "\n");
  EXPECT_EQ(AllowedCpus(), before) << "the spawning thread kept the child's CPUs";
  // Without a list, the child may run wherever its parent may.
  const std::string all = CpusOfChild({});
  if (before.size() > 1) {
    EXPECT_NE(all, "Cpus_allowed_list:\t" + std::to_string(last) + "\n") << all;
  }
}

TEST(ChildProcess, ACpuThatIsNoneIsRefusedAndTheCallerKeepsItsCpus) {
  const auto before = AllowedCpus();
  for (const int bad : {-1, CPU_SETSIZE}) {
    try {
      ChildProcess child({"/bin/true"}, {}, ChildProcess::Stderr::kCapture, {bad});
      FAIL() << "started on CPU " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("no such CPU"), std::string::npos) << e.what();
    }
    EXPECT_EQ(AllowedCpus(), before);
  }
}

}  // namespace
}  // namespace riderless::process
