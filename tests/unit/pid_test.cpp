// Pid (ideal form, seed 000 eq. 15): proportional, integral with clamp, derivative on the
// supplied rate, output limit, and preset() for bumpless transfer.
#include "flight/control/pid.hpp"

#include <gtest/gtest.h>

namespace fc = flight::control;

namespace {

TEST(Pid, ProportionalOnly) {
  fc::Pid pid({.kp = 2.0});
  EXPECT_DOUBLE_EQ(pid.update(1.5, 0.0, 0.01), 3.0);
  EXPECT_DOUBLE_EQ(pid.update(-0.5, 0.0, 0.01), -1.0);
  EXPECT_EQ(pid.integral(), 0.0);  // Ti = infinity: no integral action
}

// Integral term Kp/Ti * int e dt: constant error 1 for 1 s with Kp 2, Ti 0.5 gives 4.
TEST(Pid, IntegralAccumulatesKpOverTi) {
  fc::Pid pid({.kp = 2.0, .ti_s = 0.5});
  double u = 0.0;
  for (int k = 0; k < 100; ++k) u = pid.update(1.0, 0.0, 0.01);
  EXPECT_NEAR(pid.integral(), 4.0, 1e-12);
  EXPECT_NEAR(u, 2.0 + 4.0, 1e-12);
}

// Anti-windup: the integrator stops at integral_limit, so it recovers at once when the error
// reverses instead of first unwinding what it would have accumulated (40 here).
TEST(Pid, IntegralIsClamped) {
  fc::Pid pid({.kp = 2.0, .ti_s = 0.5, .integral_limit = 1.0});
  double u = 0.0;
  for (int k = 0; k < 1000; ++k) u = pid.update(1.0, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(pid.integral(), 1.0);
  EXPECT_DOUBLE_EQ(u, 2.0 + 1.0);
  pid.update(-1.0, 0.0, 0.01);
  EXPECT_NEAR(pid.integral(), 1.0 - 2.0 / 0.5 * 0.01, 1e-12);
  for (int k = 0; k < 1000; ++k) pid.update(-1.0, 0.0, 0.01);
  EXPECT_DOUBLE_EQ(pid.integral(), -1.0);
}

TEST(Pid, OutputIsClamped) {
  fc::Pid pid({.kp = 10.0, .output_limit = 3.0});
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, 0.01), 3.0);
  EXPECT_DOUBLE_EQ(pid.update(-1.0, 0.0, 0.01), -3.0);
  EXPECT_DOUBLE_EQ(pid.update(0.1, 0.0, 0.01), 1.0);
}

// The derivative term is Kp Td times the rate the caller supplies; the error itself is never
// differentiated, so a setpoint step (error jumps, rate zero) gives no derivative kick.
TEST(Pid, DerivativeActsOnSuppliedRate) {
  fc::Pid pid({.kp = 2.0, .td_s = 0.5});
  EXPECT_DOUBLE_EQ(pid.update(0.0, 3.0, 0.01), 3.0);  // Kp Td rate
  EXPECT_DOUBLE_EQ(pid.update(0.0, -1.0, 0.01), -1.0);
  EXPECT_DOUBLE_EQ(pid.update(10.0, 0.0, 0.01), 20.0);  // step in error: P only, no kick
  EXPECT_DOUBLE_EQ(pid.update(10.0, 0.0, 1e-6), 20.0);  // and dt does not matter
}

// Bumpless transfer: after preset(u0, 0, 0) the next update with zero error returns u0.
TEST(Pid, PresetGivesThatOutputForZeroError) {
  fc::Pid pid({.kp = 2.0, .ti_s = 0.5, .td_s = 0.1, .integral_limit = 10.0});
  for (int k = 0; k < 50; ++k) pid.update(0.7, 0.2, 0.01);  // some unrelated history
  pid.preset(4.2, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(pid.update(0.0, 0.0, 0.01), 4.2);
}

// With error and rate present at the handover, preset accounts for the P and D terms too: the next
// update returns the preset output plus only that one step of integration.
TEST(Pid, PresetAccountsForCurrentErrorAndRate) {
  fc::Pid pid({.kp = 2.0, .ti_s = 0.5, .td_s = 0.1, .integral_limit = 10.0});
  pid.preset(4.2, 0.3, -0.5);
  EXPECT_NEAR(pid.update(0.3, -0.5, 0.01), 4.2 + 2.0 / 0.5 * 0.3 * 0.01, 1e-12);
}

// A preset cannot push the integrator beyond its limit.
TEST(Pid, PresetRespectsIntegralLimit) {
  fc::Pid pid({.kp = 1.0, .ti_s = 1.0, .integral_limit = 2.0});
  pid.preset(5.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(pid.integral(), 2.0);
  pid.reset();
  EXPECT_EQ(pid.integral(), 0.0);
}

}  // namespace
