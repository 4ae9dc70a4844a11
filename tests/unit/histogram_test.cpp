// LatencyHistogram: log buckets (16 per decade), quantiles as upper bucket edges capped at the max.
#include "flight/rt/histogram.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>
#include <gtest/gtest.h>

namespace frt = flight::rt;
using H = frt::LatencyHistogram;

namespace {

constexpr int64_t kUs = 1000;  // ns per us

TEST(LatencyHistogram, EmptyIsZero) {
  const H h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile_us(0.5), 0.0);
  EXPECT_EQ(h.max_us(), 0.0);
}

// Buckets are [10^(b/16), 10^((b+1)/16)); everything at or below 1 us is bucket 0, and everything
// from 1 s up lands in the last bucket.
TEST(LatencyHistogram, BucketEdges) {
  EXPECT_EQ(H::bucket(0.0), 0);
  EXPECT_EQ(H::bucket(1.0), 0);
  EXPECT_EQ(H::bucket(1.01), 0);
  EXPECT_EQ(H::bucket(1.2), 1);  // 10^(1/16) = 1.155
  EXPECT_EQ(H::bucket(10.0 * 1.0001), 16);
  EXPECT_EQ(H::bucket(999.0), 47);
  EXPECT_EQ(H::bucket(5e6), H::kBuckets - 1);
  EXPECT_NEAR(H::upper_us(15), 10.0, 1e-12);
  EXPECT_NEAR(H::upper_us(H::kBuckets - 1), 1e6, 1e-6);
  for (int b = 0; b + 1 < H::kBuckets; ++b) EXPECT_LT(H::upper_us(b), H::upper_us(b + 1));
}

TEST(LatencyHistogram, UniformOneToThousandMicroseconds) {
  H h;
  for (int64_t us = 1; us <= 1000; ++us) h.record(us * kUs);
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.max_us(), 1000.0);  // the max is exact, not a bucket edge
  const double p50 = h.quantile_us(0.5);
  const int b = H::bucket(500.0);
  const double width = H::upper_us(b) - H::upper_us(b - 1);
  EXPECT_GE(p50, 500.0);  // an upper edge: never below the true quantile
  EXPECT_LE(std::abs(p50 - 500.0), width);
  EXPECT_EQ(h.quantile_us(1.0), 1000.0);
  EXPECT_LE(h.quantile_us(0.999), 1000.0);  // the top edge (1000) is capped by the max
  uint64_t total = 0;
  for (auto c : h.counts()) total += c;
  EXPECT_EQ(total, 1000u);
}

// For any data, quantile_us(q) lies between the true q-quantile x and min(max, x * 10^(1/16)):
// one bucket of relative resolution (15.5 %). Checked on a heavy-tailed (log-normal) sample.
TEST(LatencyHistogram, QuantilesWithinOneBucketOnLogNormal) {
  std::mt19937_64 rng(12345);
  std::lognormal_distribution<double> dist(std::log(80.0), 0.8);  // median 80 us
  std::vector<double> us;
  H h;
  for (int i = 0; i < 20000; ++i) {
    const double v = std::clamp(dist(rng), 2.0, 5e5);
    const auto ns = static_cast<int64_t>(std::llround(v * 1000.0));
    us.push_back(static_cast<double>(ns) / 1000.0);
    h.record(ns);
  }
  std::sort(us.begin(), us.end());
  const double step = std::pow(10.0, 1.0 / H::kPerDecade);
  for (double q : {0.01, 0.1, 0.5, 0.9, 0.99, 0.999}) {
    const auto idx = static_cast<size_t>(std::ceil(q * static_cast<double>(us.size()))) - 1;
    const double truth = us[idx];
    const double got = h.quantile_us(q);
    EXPECT_GE(got, truth * (1 - 1e-12)) << "q " << q;
    EXPECT_LE(got, std::min(us.back(), truth * step) * (1 + 1e-12)) << "q " << q;
  }
  EXPECT_EQ(h.max_us(), us.back());
}

// A single outlier: p50 stays at the bulk, the max and p100 report the outlier exactly.
TEST(LatencyHistogram, OutlierShowsInMaxNotMedian) {
  H h;
  for (int i = 0; i < 999; ++i) h.record(20 * kUs);
  h.record(2'500'000 * kUs);  // 2.5 s, beyond the last bucket
  EXPECT_LE(h.quantile_us(0.5), 20.0 * std::pow(10.0, 1.0 / 16));
  EXPECT_EQ(h.quantile_us(1.0), 2.5e6);
  EXPECT_EQ(h.max_us(), 2.5e6);
  EXPECT_EQ(h.counts()[H::kBuckets - 1], 1u);
}

// The exit lines of the sensor path's processes; flight-bench-rt reads them back with this format.
TEST(LatencyHistogram, SummaryLineCarriesThePercentilesTheBenchReads) {
  H h;
  for (int i = 0; i < 990; ++i) h.record(100 * kUs);
  for (int i = 0; i < 10; ++i) h.record(3000 * kUs);
  const std::string line = h.summary();
  double p50 = 0, p99 = 0, p999 = 0, mx = 0;
  unsigned long long n = 0;
  ASSERT_EQ(std::sscanf(line.c_str(), "p50 %lf / p99 %lf / p99.9 %lf / max %lf us over %llu", &p50, &p99, &p999, &mx, &n), 5)
      << line;
  EXPECT_NEAR(p50, h.quantile_us(0.5), 0.5);
  EXPECT_NEAR(p99, h.quantile_us(0.99), 0.5);
  EXPECT_NEAR(p999, 3000.0, 0.5);  // the 10 slow ones are the top 1 %
  EXPECT_EQ(mx, 3000.0);
  EXPECT_EQ(n, 1000u);
  EXPECT_LT(p99, 200.0);
}

TEST(LatencyHistogram, NonPositiveGoesToFirstBucketAndResetClears) {
  H h;
  h.record(0);
  h.record(-5);
  EXPECT_EQ(h.counts()[0], 2u);
  EXPECT_EQ(h.max_us(), 0.0);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.counts()[0], 0u);
}

}  // namespace
