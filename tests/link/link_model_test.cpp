// The link model's statistics against their closed forms, over enough samples that a wrong
// model fails by many standard deviations.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "flight/link/link_model.hpp"

using namespace flight::link;

namespace {
constexpr int kN = 200000;
constexpr uint64_t kPeriod = 10'000'000;  // 100 Hz
}  // namespace

TEST(LinkModel, SeedFourRangeIs891Metres) {
  LinkConfig::Range r;
  r.enabled = true;
  EXPECT_NEAR(LinkModel::max_range_m(r), 891.25, 0.01);
  EXPECT_NEAR(LinkModel::received_power_dbm(r, 100.0), 18.0 - 80.0, 1e-9);
  LinkConfig c;
  c.range = r;
  LinkModel m(c, 1);
  EXPECT_TRUE(m.transmit(0, {890.0, 0, 0}));
  EXPECT_FALSE(m.transmit(0, {0, 892.0, 0}));
  EXPECT_EQ(m.stats().lost_range, 1u);
}

TEST(LinkModel, BernoulliLossRate) {
  LinkConfig c;
  c.loss = 0.3;
  LinkModel m(c, 7);
  for (int i = 0; i < kN; ++i) m.transmit(i * kPeriod, {0, 0, 0});
  const double p = static_cast<double>(m.stats().lost_random) / kN;
  EXPECT_NEAR(p, 0.3, 5 * std::sqrt(0.3 * 0.7 / kN));
}

TEST(LinkModel, GilbertElliottLossAndBurstLength) {
  LinkConfig c;
  c.burst.enabled = true;
  c.burst.p_good_to_bad = 0.02;
  c.burst.p_bad_to_good = 0.25;  // mean burst 4 samples
  c.burst.loss_good = 0.0;
  c.burst.loss_bad = 1.0;
  LinkModel m(c, 3);
  int bursts = 0, lost = 0;
  bool prev_lost = false;
  for (int i = 0; i < kN; ++i) {
    const bool l = !m.transmit(i * kPeriod, {0, 0, 0});
    lost += l;
    if (l && !prev_lost) ++bursts;
    prev_lost = l;
  }
  EXPECT_NEAR(static_cast<double>(lost) / kN, LinkModel::stationary_burst_loss(c.burst), 0.01);
  EXPECT_NEAR(LinkModel::stationary_burst_loss(c.burst), 0.02 / 0.27, 1e-12);
  EXPECT_NEAR(static_cast<double>(lost) / bursts, 4.0, 0.3);  // geometric with mean 1/p_bad_to_good
}

TEST(LinkModel, ExponentialDelayMeanAndReordering) {
  LinkConfig c;
  c.latency_s = 0.005;
  c.latency_exp_mean_s = 0.030;
  c.fifo = false;
  LinkModel m(c, 11);
  double sum = 0;
  uint64_t prev = 0;
  int overtaken = 0;
  for (int i = 0; i < kN; ++i) {
    const uint64_t t = static_cast<uint64_t>(i) * 35'000'000;  // seed 001: 35 ms sampling
    const auto at = m.transmit(t, {0, 0, 0});
    ASSERT_TRUE(at);
    ASSERT_GE(*at, t + 5'000'000);
    sum += static_cast<double>(*at - t) * 1e-9;
    overtaken += *at < prev;
    prev = std::max(prev, *at);
  }
  EXPECT_NEAR(sum / kN, 0.035, 0.001);
  // A sample arrives before some earlier one unless, for its own delay x, every sample k periods
  // earlier had a delay below x + kT: P = 1 - E[prod_k (1 - exp(-(x + kT) / mu))], integrated.
  const double mu = 0.030, T = 0.035, dx = 1e-5;
  double in_order = 0;
  for (double x = 0; x < 1.0; x += dx) {
    double p = 1;
    for (int k = 1; k < 60; ++k) p *= 1 - std::exp(-(x + k * T) / mu);
    in_order += std::exp(-x / mu) / mu * p * dx;
  }
  EXPECT_NEAR(static_cast<double>(overtaken) / kN, 1 - in_order, 0.005);  // 0.210
  EXPECT_EQ(m.stats().reordered, static_cast<uint64_t>(overtaken));
}

TEST(LinkModel, FifoKeepsOrder) {
  LinkConfig c;
  c.latency_exp_mean_s = 0.050;
  LinkModel m(c, 5);
  uint64_t prev = 0;
  for (int i = 0; i < 10000; ++i) {
    const auto at = m.transmit(i * kPeriod, {0, 0, 0});
    ASSERT_TRUE(at);
    ASSERT_GE(*at, prev);
    prev = *at;
  }
  EXPECT_EQ(m.stats().reordered, 0u);
}

TEST(LinkModel, SameSeedSameLosses) {
  LinkConfig c;
  c.loss = 0.5;
  LinkModel a(c, 42), b(c, 42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.transmit(i, {0, 0, 0}).has_value(), b.transmit(i, {0, 0, 0}).has_value());
}

TEST(LinkConfig, ParsesAndRefusesBadValues) {
  LinkConfig c;
  EXPECT_EQ(parse_link_config(YAML::Load("{latency_s: 0.01, latency_exp_mean_s: 0.03, loss: 0.1, fifo: false, "
                                         "burst: {p_good_to_bad: 0.1, p_bad_to_good: 0.5}, "
                                         "range: {station_m: [0, 0, 0], tx_power_dbm: 20}}"), c), "");
  EXPECT_TRUE(c.burst.enabled);
  EXPECT_TRUE(c.range.enabled);
  EXPECT_EQ(c.range.tx_power_dbm, 20.0);
  EXPECT_FALSE(c.fifo);
  LinkConfig d;
  EXPECT_NE(parse_link_config(YAML::Load("{loss: 1.5}"), d).find("probability"), std::string::npos);
  EXPECT_NE(parse_link_config(YAML::Load("{los: 0.1}"), d).find("unknown key 'los'"), std::string::npos);
  EXPECT_NE(parse_link_config(YAML::Load("{latency_s: -1}"), d), "");
  EXPECT_NE(parse_link_config(YAML::Load("{range: {station_m: [1, 2]}}"), d), "");
  EXPECT_NE(parse_link_config(YAML::Load("{burst: {p_good_to_bad: 0.1, p_bad_to_good: 0}}"), d), "");
  EXPECT_NE(load_link_config("/nonexistent/link.yaml", d), "");
}

TEST(LinkModel, OutageLosesEverythingInItsWindowCountedFromTheFirstSample) {
  LinkConfig c;
  YAML::Node n = YAML::Load("{outage: {start_s: 1.0, end_s: 2.0}}");
  ASSERT_EQ(parse_link_config(n, c), "");
  EXPECT_TRUE(c.outage.enabled);
  LinkModel m(c, 3);
  const uint64_t t0 = 5'000'000'000;  // stamps need not start at 0
  int delivered_before = 0, delivered_in = 0, delivered_after = 0;
  for (int i = 0; i < 300; ++i) {
    const auto at = m.transmit(t0 + i * kPeriod, {0, 0, 0});
    (i < 100 ? delivered_before : i < 200 ? delivered_in : delivered_after) += at ? 1 : 0;
  }
  EXPECT_EQ(delivered_before, 100);
  EXPECT_EQ(delivered_in, 0);
  EXPECT_EQ(delivered_after, 100);
  EXPECT_EQ(m.stats().lost_outage, 100u);
  EXPECT_EQ(m.stats().lost(), 100u);
  LinkConfig bad;
  EXPECT_NE(parse_link_config(YAML::Load("{outage: {start_s: 2, end_s: 1}}"), bad), "");
  EXPECT_NE(parse_link_config(YAML::Load("{outage: {begin_s: 2}}"), bad), "");
}
