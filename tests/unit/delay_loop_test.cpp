// Exact-delay loops (delay_loop.hpp): the ultimate gain against textbook cases, the delayed
// step response against its closed form on the first delay interval, and the ultimate gain as
// the edge of stability of the simulated loop.
#include "flight/control/delay_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "flight/control/step_metrics.hpp"

namespace fc = flight::control;

namespace {

TEST(UltimateGain, ThirdOrderLagWithoutDelay) {
  // 1/(s + 1)^3: phase -180 deg at w = sqrt(3), |g| = 1/8 there.
  const fc::TransferFunction g{{1.0}, {1.0, 3.0, 3.0, 1.0}};
  const fc::UltimatePoint u = fc::ultimate_gain(g, 0.0);
  ASSERT_TRUE(u.found);
  EXPECT_NEAR(u.frequency_rad_s, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(u.gain, 8.0, 1e-5);
  EXPECT_NEAR(u.period_s, 2.0 * std::numbers::pi / std::sqrt(3.0), 1e-5);
}

TEST(UltimateGain, FirstOrderLagWithDelay) {
  // e^(-s)/(s + 1): w + atan(w) = pi, Kcr = sqrt(1 + w^2).
  double w = 2.0;
  for (int i = 0; i < 100; ++i) w = std::numbers::pi - std::atan(w);
  const fc::UltimatePoint u = fc::ultimate_gain({{1.0}, {1.0, 1.0}}, 1.0);
  ASSERT_TRUE(u.found);
  EXPECT_NEAR(u.frequency_rad_s, w, 1e-6);
  EXPECT_NEAR(u.gain, std::sqrt(1.0 + w * w), 1e-5);
  // A first-order lag alone never reaches -180 degrees.
  EXPECT_FALSE(fc::ultimate_gain({{1.0}, {1.0, 1.0}}, 0.0).found);
}

TEST(DelayLoop, FirstDelayIntervalMatchesTheClosedForm) {
  // K e^(-s)/(s + 1) in unity feedback: nothing before t = 1, then y = K (1 - e^-(t - 1)) until
  // t = 2 (the fed-back output is still zero), and K / (1 + K) in the end.
  const double K = 0.5, dt = 1e-3;
  const auto y = fc::step_response(fc::delayed_unity_feedback({{K}, {1.0, 1.0}}, 1.0), dt, 40.0);
  for (size_t k = 0; k <= 1000; ++k) EXPECT_EQ(y[k], 0.0) << k;
  for (size_t k = 1000; k <= 2000; k += 50) {
    const double t = static_cast<double>(k) * dt;
    EXPECT_NEAR(y[k], K * (1.0 - std::exp(-(t - 1.0))), 1e-6) << t;
  }
  EXPECT_NEAR(y.back(), K / (1.0 + K), 1e-6);
  EXPECT_THROW(fc::step_response(fc::delayed_unity_feedback({{K}, {1.0, 1.0}}, 1.0), 0.3, 4.0), std::invalid_argument);
}

// The simulated P loop decays just below the ultimate gain and grows just above it.
TEST(DelayLoop, UltimateGainIsTheEdgeOfStability) {
  const fc::TransferFunction g{{2.0}, {1.6, 1.0}};
  const double L = 0.7, dt = 1e-3;
  const fc::UltimatePoint u = fc::ultimate_gain(g, L);
  ASSERT_TRUE(u.found);
  auto swing = [&](double k, double from_s, double to_s) {
    const auto y = fc::step_response(fc::delayed_unity_feedback({{g.num[0] * k}, g.den}, L), dt, to_s);
    double lo = 1e9, hi = -1e9;
    for (size_t i = static_cast<size_t>(from_s / dt); i < y.size(); ++i) lo = std::min(lo, y[i]), hi = std::max(hi, y[i]);
    return hi - lo;
  };
  for (const double f : {0.97, 1.03}) {
    const double early = swing(u.gain * f, 10.0, 20.0), late = swing(u.gain * f, 50.0, 60.0);
    if (f < 1.0) EXPECT_LT(late, 0.5 * early) << f;
    else EXPECT_GT(late, 2.0 * early) << f;
  }
}

TEST(StepMetricsAbout, AgainstAGivenFinalValue) {
  // A record that ends at 0.9 while heading for 1: against 1 it has not settled and the peak of
  // 1.05 is 5 % overshoot; against its last sample it would be 16.7 %.
  std::vector<double> y;
  for (int k = 0; k <= 100; ++k) y.push_back(k <= 50 ? 1.05 * k / 50.0 : 1.05 - 0.15 * (k - 50) / 50.0);
  const auto a = fc::step_metrics_about(y, 0.01, 1.0);
  EXPECT_NEAR(a.overshoot_pct, 5.0, 1e-9);
  EXPECT_FALSE(a.settled);
  EXPECT_NEAR(a.rise_s, 0.4 / 1.05, 1e-9);
  EXPECT_NEAR(fc::step_metrics(y, 0.01).overshoot_pct, 0.15 / 0.9 * 100.0, 1e-9);
}

}  // namespace
