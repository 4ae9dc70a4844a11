#pragma once
// Bounded single-producer single-consumer ring of trivially copyable values. try_push never blocks
// and never allocates: a full queue drops the value and says so, which the RT side counts.
#include <array>
#include <atomic>
#include <cstddef>
#include <type_traits>

namespace flight::rt {

template <typename T, size_t N>
class SpscQueue {
  static_assert((N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  bool try_push(const T& v) {  // [producer]
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) return false;
    buf_[head & (N - 1)] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool try_pop(T& v) {  // [consumer]
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    v = buf_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

 private:
  std::array<T, N> buf_{};
  alignas(64) std::atomic<size_t> head_{0};
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace flight::rt
