#pragma once

// Test helper: the number of global operator new calls so far in this test binary (the
// replacement is in alloc_counter.cc), to show a code path does not allocate.

#include <cstdint>

namespace riderless::plant::testing {
std::int64_t AllocationCount();
}  // namespace riderless::plant::testing
