#pragma once

/// @file
/// Where a fleet's processes run on this host's CPUs (issue 28). A controller's period is a
/// few wake-ups in a chain (the receive thread, the loop, the plant across the socket);
/// processes the scheduler moves between cores pay for cold caches and cross-core wake-ups at
/// every one. Kept on one core, a bicycle's plant and controller hand each sample over in
/// that core's cache: measured on a 2-core VM with --rt, about 30 % less CPU per process at 1
/// and at 12 bicycles (docs/fleet.md, "CPU placement").

#include <string>
#include <vector>

namespace riderless::process {

enum class CpuPlacement {
  kAny,         ///< where the scheduler puts each process (no affinity set)
  kBicycle,     ///< bicycle i's processes on the ((i-1) mod C)-th of the C usable CPUs
  kFirstAlone,  ///< bicycle 1 on the last usable CPU, alone; the others in turn on the rest
};

/// "any", "bicycle", "first-alone". Throws std::invalid_argument naming the choices.
CpuPlacement ParseCpuPlacement(const std::string& name);
std::string ToString(CpuPlacement placement);

/// The CPUs the calling thread may run on, ascending (its affinity mask, which the cgroup's
/// cpuset already narrows).
std::vector<int> AllowedCpus();

/// AllowedCpus() as the first call found it, kept: every child a launcher places is placed
/// from the one set, whatever the spawning thread's mask is later.
const std::vector<int>& CpusAtStart();

/// The CPUs bicycle `bicycle_id` (1-based) runs on under `placement`, out of `allowed`
/// (CpusAtStart() when not given);
/// empty for kAny (no affinity: where the parent may). Throws std::invalid_argument when the
/// placement needs more CPUs than `allowed` has (kFirstAlone: two).
std::vector<int> CpusOfBicycle(CpuPlacement placement, int bicycle_id,
                               const std::vector<int>& allowed = CpusAtStart());

}  // namespace riderless::process
