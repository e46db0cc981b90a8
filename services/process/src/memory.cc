#include "riderless/process/memory.h"

#include <malloc.h>

namespace riderless::process {

bool PinMallocThresholds() noexcept {
  // Each call sets mp_.no_dyn_threshold: free() no longer moves either threshold.
  return mallopt(M_MMAP_THRESHOLD, kMallocThresholdBytes) == 1 &&
         mallopt(M_TRIM_THRESHOLD, kMallocThresholdBytes) == 1;
}

}  // namespace riderless::process
