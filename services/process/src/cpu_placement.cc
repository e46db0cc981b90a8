#include "riderless/process/cpu_placement.h"

#include <pthread.h>
#include <sched.h>

#include <stdexcept>

namespace riderless::process {

CpuPlacement ParseCpuPlacement(const std::string& name) {
  if (name == "any") return CpuPlacement::kAny;
  if (name == "bicycle") return CpuPlacement::kBicycle;
  if (name == "first-alone") return CpuPlacement::kFirstAlone;
  throw std::invalid_argument("unknown CPU placement '" + name + "': any, bicycle or first-alone");
}

std::string ToString(CpuPlacement placement) {
  switch (placement) {
    case CpuPlacement::kAny: return "any";
    case CpuPlacement::kBicycle: return "bicycle";
    case CpuPlacement::kFirstAlone: return "first-alone";
  }
  return "any";
}

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

const std::vector<int>& CpusAtStart() {
  static const std::vector<int> cpus = AllowedCpus();
  return cpus;
}

std::vector<int> CpusOfBicycle(CpuPlacement placement, int bicycle_id, const std::vector<int>& allowed) {
  if (bicycle_id < 1) throw std::invalid_argument("bicycle ids start at 1");
  if (placement == CpuPlacement::kAny) return {};
  const auto c = static_cast<int>(allowed.size());
  if (placement == CpuPlacement::kBicycle) {
    if (c < 1) throw std::invalid_argument("no usable CPU to place bicycles on");
    return {allowed[(bicycle_id - 1) % c]};
  }
  if (c < 2) {
    throw std::invalid_argument("CPU placement first-alone needs two usable CPUs, this process has " +
                                std::to_string(c));
  }
  if (bicycle_id == 1) return {allowed.back()};
  return {allowed[(bicycle_id - 2) % (c - 1)]};
}

}  // namespace riderless::process
