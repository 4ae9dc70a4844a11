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

class SampleQueue {
 public:
  explicit SampleQueue(size_t capacity) : capacity_(capacity), wake_at_(capacity / 4 > 0 ? capacity / 4 : 1) {}
  // log time is taken under the lock, so that the queue (and the file) is in log-time order.
  void push(uint16_t channel, uint64_t publish_ns, const uint8_t* data, size_t size) {
    Sample s{channel, 0, publish_ns, std::vector<uint8_t>(data, data + size)};
    {
      std::lock_guard<std::mutex> l(m_);
      if (q_.size() >= capacity_) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      s.log_ns = now_ns();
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
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Sample> q_;
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace flight::recorder
