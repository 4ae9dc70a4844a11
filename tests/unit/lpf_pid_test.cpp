// LpfPid (seed 002 eq. 19-20, Tustin): each term against its continuous counterpart, the
// derivative weight, anti-windup, and preset() for bumpless transfer.
#include "flight/control/lpf_pid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace fc = flight::control;

namespace {

constexpr double kT = 0.001;

TEST(LpfPid, ProportionalOnlyWithoutFilter) {
  fc::LpfPid c({.kp = 3.0}, kT);
  EXPECT_DOUBLE_EQ(c.update(1.0, 0.25), 3.0 * 0.75);
  EXPECT_DOUBLE_EQ(c.update(0.0, -1.0), 3.0);
}

// F = 1/(Tf s + 1): a unit step of the measurement seen through Kp = 1, r = 0 follows
// -(1 - exp(-t/Tf)); Tustin at T = Tf/50 is within 1e-4 of it.
TEST(LpfPid, MeasurementFilterFollowsTheFirstOrderLag) {
  const double tf = 0.05;
  fc::LpfPid c({.kp = 1.0, .tf_s = tf}, kT);
  c.update(0.0, 0.0);  // primes the filter at 0
  double worst = 0.0;
  for (int k = 1; k <= 300; ++k) {
    const double u = c.update(0.0, 1.0);
    // The Tustin step response is the continuous one sampled half a period later, minus the
    // half step the trapezoid takes at once.
    const double t = k * kT;
    worst = std::max(worst, std::abs(-u - (1.0 - std::exp(-(t - 0.5 * kT) / tf))));
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_NEAR(c.filtered(), 1.0 - std::exp(-0.3 / tf), 1e-3);
}

// Kd s/(N s + 1) on a ramp of slope 2: settles at 2 Kd (its steady-state), with the lag N.
TEST(LpfPid, FilteredDerivativeOfARampSettlesAtKdTimesTheSlope) {
  fc::LpfPid c({.kd = 0.5, .n_s = 0.01, .derivative_weight = 1.0}, kT);
  double u = 0.0;
  for (int k = 0; k <= 200; ++k) u = c.update(2.0 * k * kT, 0.0);
  EXPECT_NEAR(u, 1.0, 1e-6);
  // After one time constant N: 1 - exp(-1) of the final value, to discretisation accuracy.
  fc::LpfPid c2({.kd = 0.5, .n_s = 0.01, .derivative_weight = 1.0}, kT);
  for (int k = 0; k <= 10; ++k) u = c2.update(2.0 * k * kT, 0.0);
  EXPECT_NEAR(u, 1.0 - std::exp(-1.0), 0.01);
}

// A reference step: the error form (b = 1) kicks by 2 Kd / (2 N + T) and decays with the
// Tustin pole (2N - T)/(2N + T); differentiating the measurement only (b = 0) gives no kick.
TEST(LpfPid, DerivativeWeightDecidesTheSetpointKick) {
  const double kd = 0.2, n = 0.005;
  fc::LpfPid err({.kd = kd, .n_s = n, .derivative_weight = 1.0}, kT);
  fc::LpfPid meas({.kd = kd, .n_s = n, .derivative_weight = 0.0}, kT);
  err.update(0.0, 0.0);
  meas.update(0.0, 0.0);
  const double kick = err.update(1.0, 0.0);
  EXPECT_NEAR(kick, 2.0 * kd / (2.0 * n + kT), 1e-12);
  EXPECT_NEAR(err.update(1.0, 0.0), kick * (2.0 * n - kT) / (2.0 * n + kT), 1e-12);
  EXPECT_NEAR(err.derivative_pole(), (2.0 * n - kT) / (2.0 * n + kT), 1e-15);
  EXPECT_DOUBLE_EQ(meas.update(1.0, 0.0), 0.0);
}

// Ki/s by the trapezoid: a constant error 1 for 1 s gives Ki (the priming sample counts its
// error once, as a step from that error).
TEST(LpfPid, IntegralIsTrapezoidal) {
  fc::LpfPid c({.ki = 4.0}, kT);
  double u = 0.0;
  for (int k = 0; k < 1000; ++k) u = c.update(1.0, 0.0);
  EXPECT_NEAR(u, 4.0 * 1000 * kT, 1e-9);
}

TEST(LpfPid, IntegralStopsWhileSaturated) {
  fc::LpfPid c({.kp = 1.0, .ki = 10.0, .output_limit = 2.0}, kT);
  for (int k = 0; k < 5000; ++k) EXPECT_LE(c.update(5.0, 0.0), 2.0);
  // kp e = 5 already exceeds the limit: the integral must not have grown behind it.
  EXPECT_LT(c.integral(), 0.1);
  // So the output leaves the limit as soon as the error falls.
  const double u = c.update(1.0, 0.0);
  EXPECT_NEAR(u, 1.0 + c.integral(), 1e-12);
  EXPECT_LT(c.update(1.0, 0.0), 2.0);
}

TEST(LpfPid, IntegralLimit) {
  fc::LpfPid c({.ki = 100.0, .integral_limit = 0.5}, kT);
  for (int k = 0; k < 1000; ++k) c.update(1.0, 0.0);
  EXPECT_DOUBLE_EQ(c.integral(), 0.5);
}

// Bumpless transfer: after preset(u0, r, y, dy) the next update(r, y) returns u0, and on the
// ramp the measurement keeps moving along the output stays at u0 while the error does not
// change (P and I see the same error, D the same slope).
TEST(LpfPid, PresetContinuesTheGivenOutput) {
  const fc::LpfPidGains g{.kp = 7.0, .ki = 3.0, .kd = 0.8, .n_s = 0.01, .tf_s = 0.004, .derivative_weight = 0.0};
  for (const double rate : {0.0, 0.7, -2.0}) {
    fc::LpfPid c(g, kT);
    c.update(0.3, 0.1);  // some history the preset must override
    c.update(0.5, 0.2);
    c.preset(1.25, 0.4, 0.1, rate);
    EXPECT_NEAR(c.update(0.4, 0.1), 1.25, 1e-12) << rate;
    // Filtered value continues the ramp with the steady-state lag Tf * rate.
    EXPECT_NEAR(c.filtered(), 0.1 - g.tf_s * rate, 1e-12);
  }
  // With the reference moving with the measurement, the error stays constant: output constant.
  fc::LpfPid c({.kp = 7.0, .kd = 0.8, .n_s = 0.01, .tf_s = 0.004, .derivative_weight = 0.0}, kT);
  const double rate = 0.5;
  c.preset(-0.3, 0.2, 0.1, rate);
  for (int k = 0; k < 50; ++k) {
    const double y = 0.1 + rate * k * kT;
    EXPECT_NEAR(c.update(0.2 + rate * k * kT, y), -0.3, 1e-9) << k;
  }
}

TEST(LpfPid, ShiftIntegralMovesTheNextOutput) {
  fc::LpfPid a({.kp = 2.0, .ki = 1.0, .kd = 0.1, .n_s = 0.02, .tf_s = 0.01}, kT);
  fc::LpfPid b = a;
  a.update(1.0, 0.0);
  b.update(1.0, 0.0);
  b.shift_integral(0.75);
  EXPECT_NEAR(b.update(0.9, 0.2) - a.update(0.9, 0.2), 0.75, 1e-12);
}

TEST(LpfPid, RejectsUnusableGains) {
  EXPECT_THROW(fc::LpfPid({.kd = 1.0, .n_s = 0.0}, kT), std::invalid_argument);
  EXPECT_THROW(fc::LpfPid({.kp = NAN}, kT), std::invalid_argument);
  EXPECT_THROW(fc::LpfPid({.tf_s = -1.0}, kT), std::invalid_argument);
  EXPECT_THROW(fc::LpfPid({.kp = 1.0}, 0.0), std::invalid_argument);
  EXPECT_STREQ(fc::lpf_pid_gains_problem({.kp = 1.0, .kd = 1.0, .n_s = 0.01}), "");
}

// Closed loop on the double integrator J theta'' = u (a multirotor axis): the default attitude
// gains of the lpf_pid plugin settle a 0.1 rad step without overshoot above 15 %.
TEST(LpfPid, StabilisesADoubleIntegrator) {
  const double t = 0.002;
  fc::LpfPid c({.kp = 100.0, .ki = 50.0, .kd = 17.0, .n_s = 0.006, .tf_s = 0.003, .derivative_weight = 0.0}, t);
  double th = 0.0, om = 0.0, peak = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double u = c.update(0.1, th);
    om += u * t;
    th += om * t;
    peak = std::max(peak, th);
  }
  EXPECT_NEAR(th, 0.1, 1e-3);
  EXPECT_LT(peak, 0.115);
}

}  // namespace
