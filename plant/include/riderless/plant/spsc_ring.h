#pragma once

/// @file
/// A bounded, lock-free single-producer/single-consumer ring of trivially copyable values.
/// The real-time side pushes (never blocks, never allocates: a full ring refuses the push);
/// a background thread pops. Capacity is fixed at construction (the one allocation).

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace riderless::plant {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds trivially copyable values");

 public:
  /// Holds up to `capacity` values (≥ 1). Throws std::invalid_argument for 0.
  explicit SpscRing(std::size_t capacity) : size_(capacity + 1), slots_(new T[capacity + 1]) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity 0; expected ≥ 1");
  }

  /// Producer only. False (and nothing stored) if the ring is full. **Real-time safe.**
  bool TryPush(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = head + 1 == size_ ? 0 : head + 1;
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = value;
    head_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer only. False if empty.
  bool TryPop(T* out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *out = slots_[tail];
    tail_.store(tail + 1 == size_ ? 0 : tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const noexcept { return size_ - 1; }

 private:
  // Producer and consumer indices on separate cache lines.
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  const std::size_t size_;
  std::unique_ptr<T[]> slots_;
};

}  // namespace riderless::plant
