#pragma once
// Hands samples from the DDS listener threads to the one writer thread. push() never waits on
// the writer or the disk: it holds the lock only to move a sample in, and when the queue is full
// it drops the sample and counts it (a recorder must never slow the flight down).
// The writer is woken only when a quarter of the queue is full, else it polls every batch period:
// waking it per sample cost a context switch per message, most of the recorder's CPU.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

namespace flight::recorder {

struct Sample {
  uint16_t channel = 0;
  uint64_t log_ns = 0, publish_ns = 0;
  std::vector<uint8_t> data;
};

// The clock of log_time. Real time: CLOCK_MONOTONIC at receipt. Lockstep: simulated time, so
// that a lockstep recording plots on one time axis with its stamps and a stall while the
// simulator waits is not mistaken for a gap. A lockstep stream's message is logged at its own
// stamp (the simulated instant it belongs to); a message of an unstepped topic at the newest
// stamp seen so far, the simulated time of its receipt. Receipt order across topics is not
// stamp order (each topic's history arrives on its own when a reader matches), so in lockstep
// the file is in log-time order per channel, not across channels; MCAP allows that, and its
// indexed readers sort.
enum class LogClock { monotonic, simulated };

class SampleQueue {
 public:
  explicit SampleQueue(size_t capacity, LogClock clock = LogClock::monotonic)
      : capacity_(capacity), wake_at_(capacity / 4 > 0 ? capacity / 4 : 1), clock_(clock) {}
  // log time is taken under the lock, so that in real time the queue (and the file) is in
  // log-time order.
  // sim_stamped: publish_ns is simulated time (a lockstep stream) and may advance the clock.
  void push(uint16_t channel, uint64_t publish_ns, const uint8_t* data, size_t size, bool sim_stamped = false) {
    Sample s{channel, 0, publish_ns, std::vector<uint8_t>(data, data + size)};
    {
      std::lock_guard<std::mutex> l(m_);
      if (q_.size() >= capacity_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      if (clock_ == LogClock::monotonic) {
        s.log_ns = now_ns();
      } else {
        if (sim_stamped && publish_ns > sim_now_) sim_now_ = publish_ns;
        s.log_ns = sim_stamped ? publish_ns : sim_now_;
      }
      q_.push_back(std::move(s));
      if (q_.size() != wake_at_) return;
    }
    cv_.notify_one();
  }
  // Moves out everything queued after waiting up to timeout (less when the queue fills up).
  void pop_all(std::vector<Sample>& out, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait_for(l, timeout, [&] { return q_.size() >= wake_at_; });
    while (!q_.empty()) {
      out.push_back(std::move(q_.front()));
      q_.pop_front();
    }
  }
  [[nodiscard]] uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  static uint64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<uint64_t>(ts.tv_sec) * 1'000'000'000ull + static_cast<uint64_t>(ts.tv_nsec);
  }

 private:
  size_t capacity_, wake_at_;
  LogClock clock_;
  uint64_t sim_now_ = 0;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Sample> q_;
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace flight::recorder
