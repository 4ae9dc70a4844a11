#pragma once
// Waiting on a lockstep step: a listener thread hands values stamped with a step index to a thread
// that waits for a given step (or gives up after a wall-clock timeout, so that a dead neighbour
// makes the waiter fail loudly instead of hanging).
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>

namespace flight::dds {

// flight-sim's exit code when a lockstep flight never got going: its neighbours did not all
// match, or step 0 was never answered. Nothing has been simulated yet, so flight-sitl may start
// the flight again from nothing (with new processes, hence new DDS participants).
inline constexpr int kExitStartStalled = 7;

template <typename T>
class StepMailbox {
 public:
  void put(uint64_t step, const T& value) {
    {
      std::lock_guard<std::mutex> l(m_);
      if (step < next_wanted_) return;  // a step already consumed: a duplicate or a late sample
      items_[step] = value;
    }
    cv_.notify_all();
  }
  // Waits for `step`; drops everything older. nullopt on timeout.
  std::optional<T> take(uint64_t step, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> l(m_);
    const bool ok = cv_.wait_for(l, timeout, [&] { return items_.count(step) > 0 || closed_; });
    if (!ok || !items_.count(step)) return std::nullopt;
    T v = items_[step];
    items_.erase(items_.begin(), items_.upper_bound(step));
    next_wanted_ = step + 1;
    return v;
  }
  // As if the value taken for `step` had never come: a later put for it is taken again (fault
  // injection: a lost sample).
  void forget(uint64_t step) {
    std::lock_guard<std::mutex> l(m_);
    items_.erase(step);
    if (next_wanted_ > step) next_wanted_ = step;
  }
  void close() {
    {
      std::lock_guard<std::mutex> l(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::map<uint64_t, T> items_;
  uint64_t next_wanted_ = 0;
  bool closed_ = false;
};

}  // namespace flight::dds
