#pragma once
// Fixed-bucket latency histogram: logarithmic buckets from 1 us to ~1 s, recorded in O(1) without
// allocation from the RT thread; percentiles are read from a copy on another thread.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

namespace flight::rt {

class LatencyHistogram {
 public:
  static constexpr int kBuckets = 96;  // 16 per decade over six decades (1 us .. 1 s)
  static constexpr double kPerDecade = 16.0;

  void record(int64_t ns) {
    const double us = ns <= 0 ? 0.0 : static_cast<double>(ns) / 1000.0;
    ++counts_[bucket(us)];
    ++count_;
    if (us > max_us_) max_us_ = us;
  }
  void reset() { *this = LatencyHistogram{}; }

  // Upper edge of bucket b in microseconds.
  static double upper_us(int b) { return std::pow(10.0, (b + 1) / kPerDecade); }
  static int bucket(double us) {
    if (us <= 1.0) return 0;
    const int b = static_cast<int>(std::log10(us) * kPerDecade);
    return b >= kBuckets ? kBuckets - 1 : b;
  }
  // Upper bucket edge below which a fraction q of the samples lie (never above the max seen).
  [[nodiscard]] double quantile_us(double q) const {
    if (count_ == 0) return 0.0;
    const auto target = static_cast<uint64_t>(std::ceil(q * static_cast<double>(count_)));
    uint64_t seen = 0;
    for (int b = 0; b < kBuckets; ++b) {
      seen += counts_[b];
      // The last bucket also holds everything beyond 1 s: its only true upper bound is the max.
      if (seen >= target) return b == kBuckets - 1 ? max_us_ : std::min(upper_us(b), max_us_);
    }
    return max_us_;
  }
  // One line for a log: "p50 56 / p99 205 / p99.9 422 / max 1746 us over 5000".
  [[nodiscard]] std::string summary() const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "p50 %.0f / p99 %.0f / p99.9 %.0f / max %.0f us over %llu", quantile_us(0.5),
                  quantile_us(0.99), quantile_us(0.999), max_us_, static_cast<unsigned long long>(count_));
    return buf;
  }
  [[nodiscard]] uint64_t count() const { return count_; }
  [[nodiscard]] double max_us() const { return max_us_; }
  [[nodiscard]] const std::array<uint64_t, kBuckets>& counts() const { return counts_; }

 private:
  std::array<uint64_t, kBuckets> counts_{};
  uint64_t count_ = 0;
  double max_us_ = 0.0;
};

}  // namespace flight::rt
