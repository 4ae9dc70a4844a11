// SISO transfer functions and seed 002's loop G K / (1 + G K F) on textbook cases.
#include "flight/control/siso_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

namespace fc = flight::control;

namespace {

TEST(SisoLoop, PolyMul) {
  const auto c = fc::poly_mul({1.0, 2.0}, {1.0, -3.0, 1.0});  // (s + 2)(s^2 - 3 s + 1)
  ASSERT_EQ(c.size(), 4u);
  EXPECT_DOUBLE_EQ(c[0], 1.0);
  EXPECT_DOUBLE_EQ(c[1], -1.0);
  EXPECT_DOUBLE_EQ(c[2], -5.0);
  EXPECT_DOUBLE_EQ(c[3], 2.0);
}

TEST(SisoLoop, RealisationHasTheTransferFunctionsStepResponse) {
  // (s + 3)/((s + 1)(s + 2)): step response 3/2 - 2 e^-t + 1/2 e^-2t.
  const auto y = fc::step_response(fc::realise({{1.0, 3.0}, {1.0, 3.0, 2.0}}), 0.01, 5.0);
  for (size_t k = 0; k < y.size(); k += 50) {
    const double t = static_cast<double>(k) * 0.01;
    EXPECT_NEAR(y[k], 1.5 - 2.0 * std::exp(-t) + 0.5 * std::exp(-2.0 * t), 1e-9) << t;
  }
  // A biproper one keeps its feed-through.
  const auto s = fc::realise({{2.0, 1.0}, {1.0, 4.0}});
  EXPECT_DOUBLE_EQ(s.D(0, 0), 2.0);
  EXPECT_THROW(fc::realise({{1.0, 0.0, 0.0}, {1.0, 1.0}}), std::invalid_argument);
}

TEST(SisoLoop, ClosedLoopIsGKOverOnePlusGKF) {
  // G = 1/s, K = 4, F = 1/(0.1 s + 1): T = 4 (0.1 s + 1)/(0.1 s^2 + s + 4), DC gain 1, and
  // poles -5 +- j 4.36: overshoot with the zero at -10.
  const auto c = fc::closed_loop({{1.0}, {1.0, 0.0}}, {{4.0}, {1.0}}, fc::lowpass_tf(0.1));
  const auto y = fc::step_response(c, 0.001, 4.0);
  const auto direct = fc::step_response(fc::realise({{0.4, 4.0}, {0.1, 1.0, 4.0}}), 0.001, 4.0);
  ASSERT_EQ(y.size(), direct.size());
  for (size_t k = 0; k < y.size(); ++k) ASSERT_NEAR(y[k], direct[k], 1e-9) << k;
  EXPECT_NEAR(y.back(), 1.0, 1e-6);
}

// G = 1/s, K = 1, F = 1: S = s/(s + 1), T = 1/(s + 1), so |S|^2 + |T|^2 = 1 at every frequency
// and |S| alone approaches 1 from below; U = S here, so W2 = 1 adds it again.
TEST(SisoLoop, MixedSensitivityNormOfATextbookLoop) {
  const fc::TransferFunction g{{1.0}, {1.0, 0.0}}, k{{1.0}, {1.0}}, f{{1.0}, {1.0}}, one{{1.0}, {1.0}}, zero{{0.0}, {1.0}};
  EXPECT_NEAR(fc::mixed_sensitivity_norm(g, k, f, one, zero, one, 1e-3, 1e3, 601), 1.0, 1e-12);
  double at = 0.0;
  const double s_only = fc::mixed_sensitivity_norm(g, k, f, one, zero, zero, 1e-3, 1e3, 601, &at);
  EXPECT_NEAR(s_only, 1.0 / std::sqrt(1.0 + 1e-6), 1e-9);  // |S(j 1000)|
  EXPECT_NEAR(at, 1e3, 1e-6);
  EXPECT_NEAR(fc::mixed_sensitivity_norm(g, k, f, one, one, zero, 1e-3, 1e3, 601), std::sqrt(2.0) * s_only, 1e-9);
}

TEST(SisoLoop, LpfPidTransferFunctionIsEq19) {
  // At s = j w the realisation equals Kp + Ki/s + Kd s/(N s + 1).
  const double kp = 2.0, ki = 3.0, kd = 0.5, n = 0.1;
  const auto tf = fc::lpf_pid_tf(kp, ki, kd, n);
  const std::complex<double> s(0.0, 7.0);
  auto eval = [&](const std::vector<double>& p) {
    std::complex<double> v = 0.0;
    for (double c : p) v = v * s + c;
    return v;
  };
  const std::complex<double> want = kp + ki / s + kd * s / (n * s + 1.0);
  EXPECT_NEAR(std::abs(eval(tf.num) / eval(tf.den) - want), 0.0, 1e-12);
}

}  // namespace
