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
