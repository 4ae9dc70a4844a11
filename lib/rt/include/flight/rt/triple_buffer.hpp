#pragma once
// Latest-value handoff from one writer thread to one reader thread, lock-free and wait-free on
// both sides: three slots, the writer fills its back slot and swaps it with the middle one, the
// reader swaps the middle one with its front slot when a new value is flagged. Used for the
// estimate and setpoint that the DDS listener threads hand to the RT loop (realtime_tools'
// RealtimeBuffer takes a mutex; this does not).
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace flight::rt {

template <typename T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "the RT side copies values without allocating");

 public:
  // [writer thread]
  void write(const T& value) {
    slots_[back_] = value;
    const uint8_t prev = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndex;
    ever_.store(true, std::memory_order_release);
  }

  // [reader thread] Copies the newest value into out; returns false when nothing new arrived
  // since the last call (out keeps the previous value).
  bool read(T& out) {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) {
      out = slots_[front_];
      return false;
    }
    const uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = prev & kIndex;
    out = slots_[front_];
    return true;
  }

  // [any thread] Whether anything was ever written.
  [[nodiscard]] bool has_value() const { return ever_.load(std::memory_order_acquire); }

 private:
  static constexpr uint8_t kFresh = 0x4, kIndex = 0x3;
  T slots_[3]{};
  uint8_t back_ = 0;                    // writer's own
  std::atomic<uint8_t> middle_{1};      // shared: index | fresh flag
  uint8_t front_ = 2;                   // reader's own
  std::atomic<bool> ever_{false};
};

}  // namespace flight::rt
