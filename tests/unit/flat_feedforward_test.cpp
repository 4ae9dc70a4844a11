// FlatFeedforward: the tilt that flies a reference acceleration, in the heading frame, its rate
// from successive references, and the start without a rate kick.
#include "flight/control/flat_feedforward.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = flight::control;

namespace {

constexpr double kG = 9.81;

TEST(FlatFeedforward, TiltPointsTheThrustAlongTheAccelerationPlusGravity) {
  fc::FlatFeedforward f(kG, 0.5);
  // 1 m/s^2 forward (+x) heading +x: pitch forward by atan(1 / g), no roll.
  fc::FlatTilt t = f.update(Eigen::Vector3d(1.0, 0.0, 0.0), 0.0, 0.002);
  EXPECT_NEAR(t.pitch, std::atan2(1.0, kG), 1e-12);
  EXPECT_NEAR(t.roll, 0.0, 1e-12);
  // 1 m/s^2 to the left (+y) heading +x: roll negative (thrust toward +y in FLU).
  f.reset();
  t = f.update(Eigen::Vector3d(0.0, 1.0, 0.0), 0.0, 0.002);
  EXPECT_NEAR(t.roll, -std::atan2(1.0, kG), 1e-12);
  EXPECT_NEAR(t.pitch, 0.0, 1e-12);
  // The same world acceleration seen heading +y (north) is a forward one.
  f.reset();
  t = f.update(Eigen::Vector3d(0.0, 1.0, 0.0), M_PI / 2, 0.002);
  EXPECT_NEAR(t.pitch, std::atan2(1.0, kG), 1e-12);
  EXPECT_NEAR(t.roll, 0.0, 1e-12);
  // Climbing while accelerating forward needs less tilt for the same horizontal acceleration.
  f.reset();
  t = f.update(Eigen::Vector3d(1.0, 0.0, 2.0), 0.0, 0.002);
  EXPECT_NEAR(t.pitch, std::atan2(1.0, kG + 2.0), 1e-12);
}

TEST(FlatFeedforward, TiltIsLimitedAndNeverAsksForThrustDownward) {
  fc::FlatFeedforward f(kG, 0.3);
  const fc::FlatTilt t = f.update(Eigen::Vector3d(50.0, -50.0, -30.0), 0.0, 0.002);
  EXPECT_NEAR(t.pitch, 0.3, 1e-12);
  EXPECT_NEAR(t.roll, 0.3, 1e-12);
  EXPECT_TRUE(std::isfinite(t.pitch_rate) && std::isfinite(t.roll_rate));
}

TEST(FlatFeedforward, RateFollowsAnAccelerationRampAndStartsWithoutAKick) {
  fc::FlatFeedforward f(kG, 0.5, 0.03, 5.0);
  const double dt = 0.002, jerk = 0.5;  // m/s^3 forward
  // The first sample has no predecessor: no rate, however large the acceleration already is.
  fc::FlatTilt t = f.preset(Eigen::Vector3d(2.0, 0.0, 0.0), 0.0);
  EXPECT_EQ(t.pitch_rate, 0.0);
  double a = 2.0;
  for (int i = 0; i < 1000; ++i) {  // 2 s, many filter time constants
    a += jerk * dt;
    t = f.update(Eigen::Vector3d(a, 0.0, 0.0), 0.0, dt);
  }
  // d/dt atan(a / g) = (jerk / g) / (1 + (a / g)^2)
  const double want = (jerk / kG) / (1.0 + (a / kG) * (a / kG));
  EXPECT_NEAR(t.pitch_rate, want, 0.02 * want);
  EXPECT_NEAR(t.roll_rate, 0.0, 1e-12);
  // A jump in the reference (a new mission item) is bounded by the rate limit.
  t = f.update(Eigen::Vector3d(-a, 0.0, 0.0), 0.0, dt);
  EXPECT_LE(std::abs(t.pitch_rate), 5.0 + 1e-12);
}

}  // namespace
