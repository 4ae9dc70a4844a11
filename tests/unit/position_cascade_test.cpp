// PositionCascade: position -> velocity -> tilt in the heading frame, its limits, and preset().
#include "flight/control/position_cascade.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = flight::control;

namespace {

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

TEST(PositionCascade, TiltsTowardTheReference) {
  fc::PositionCascade c{fc::PositionCascadeGains{}};
  // Reference 1 m ahead (+x) and 1 m to the right (-y), heading along +x.
  const fc::TiltReference t = c.update(kZero, kZero, Eigen::Vector3d(1.0, -1.0, 0.0), kZero, kZero, 0.0, 0.002);
  EXPECT_GT(t.pitch, 0.0);  // thrust toward +x
  EXPECT_GT(t.roll, 0.0);   // thrust toward -y
}

TEST(PositionCascade, TheSpeedLoopRunsInTheHeadingFrame) {
  fc::PositionCascade a{fc::PositionCascadeGains{}}, b{fc::PositionCascadeGains{}};
  // The same reference 0.3 m north; heading east the vehicle must roll (thrust to its left),
  // heading north it must pitch, by the same amount.
  const Eigen::Vector3d ref(0.0, 0.3, 0.0);
  const fc::TiltReference east = a.update(kZero, kZero, ref, kZero, kZero, 0.0, 0.002);
  const fc::TiltReference north = b.update(kZero, kZero, ref, kZero, kZero, M_PI / 2, 0.002);
  EXPECT_NEAR(east.pitch, 0.0, 1e-12);
  EXPECT_NEAR(north.roll, 0.0, 1e-12);
  EXPECT_LT(east.roll, 0.0);
  EXPECT_NEAR(-east.roll, north.pitch, 1e-12);
}

TEST(PositionCascade, TiltAndSpeedAreLimited) {
  fc::PositionCascadeGains g;
  g.max_tilt_rad = 0.2;
  fc::PositionCascade c(g);
  const fc::TiltReference t = c.update(kZero, kZero, Eigen::Vector3d(100.0, 0.0, 0.0), kZero, kZero, 0.0, 0.002);
  EXPECT_NEAR(t.pitch, 0.2, 1e-12);
}

TEST(PositionCascade, PresetStartsAtTheCurrentTilt) {
  fc::PositionCascade c{fc::PositionCascadeGains{}};
  const Eigen::Vector3d v(0.2, -0.1, 0.0);
  c.preset({0.05, -0.03}, v);
  // On the reference and moving with it: the first output is the tilt the vehicle has.
  const fc::TiltReference t = c.update(kZero, v, kZero, v, kZero, 0.0, 0.002);
  EXPECT_NEAR(t.roll, 0.05, 1e-6);
  EXPECT_NEAR(t.pitch, -0.03, 1e-6);
}

}  // namespace

namespace {

TEST(PositionCascade, FeedsTheReferencesAccelerationForwardAsTilt) {
  // On the reference (no error) with the reference accelerating 1 m/s^2 forward, the tilt asked
  // for is the one that produces that acceleration plus the speed loop's D term on the
  // acceleration error; without feed-forward only that D term (Kps Tds = 0.0675 rad).
  fc::PositionCascadeGains g;
  fc::PositionCascade on(g);
  g.acceleration_feedforward = false;
  fc::PositionCascade off(g);
  const Eigen::Vector3d acc(1.0, 0.0, 0.0);
  const fc::TiltReference a = on.update(kZero, kZero, kZero, kZero, acc, 0.0, 0.002);
  const fc::TiltReference b = off.update(kZero, kZero, kZero, kZero, acc, 0.0, 0.002);
  const double d_term = 0.45 * 0.15 * 1.0;
  EXPECT_NEAR(b.pitch, d_term, 1e-9);
  EXPECT_NEAR(a.pitch, std::atan2(1.0, 9.81) + d_term, 1e-9);
  // preset() takes the current tilt with the feed-forward in it: the next tilt is that one (plus
  // the D term, as the vehicle does not accelerate yet), not that one plus the feed-forward.
  fc::PositionCascade c{fc::PositionCascadeGains{}};
  c.preset({0.0, 0.15}, kZero, acc, 0.0);
  const fc::TiltReference t = c.update(kZero, kZero, kZero, kZero, acc, 0.0, 0.002);
  EXPECT_NEAR(t.pitch, 0.15 + d_term, 1e-9);
  EXPECT_EQ(t.pitch_rate, 0.0);
}

}  // namespace
