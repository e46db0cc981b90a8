#pragma once

/// @file
/// How the process's allocator gives memory back: a service's resident memory stays flat over
/// an hour only if what is freed goes back, whoever frees it.

namespace riderless::process {

/// Pins glibc's malloc thresholds at their defaults: a block of 128 KiB or more gets a mapping
/// of its own, unmapped at free, and the heap's top is trimmed above 128 KiB (M_MMAP_THRESHOLD
/// set explicitly turns off the dynamic thresholds, M_TRIM_THRESHOLD included).
///
/// Left dynamic, glibc raises the threshold to the size of every mapped block freed (up to
/// 32 MiB): from then on blocks of that size come from the allocating thread's arena, and the
/// arena keeps one when it is freed. Cyclone DDS allocates a receive buffer anew whenever one
/// fills and frees the old one (bus::kCycloneReceiveBufferBytes): after the first rollover the
/// receive thread's arena held two buffers, one of them free, which under mlockall (--rt)
/// stayed resident, a step of a whole buffer in the plant's memory (an hour's soak: +1.0 MB at
/// 55 min, docs/failover.md). Pinned, each buffer is its own mapping and goes back at free.
///
/// Call it first in main(), before any thread or participant exists. Returns false when glibc
/// refused (the thresholds stay dynamic). Async-signal-unsafe; no allocation.
bool PinMallocThresholds() noexcept;

/// The threshold pinned (bytes): glibc's default M_MMAP_THRESHOLD and M_TRIM_THRESHOLD.
inline constexpr int kMallocThresholdBytes = 128 * 1024;

}  // namespace riderless::process
