// Sliding-mode altitude control, seed 000 eq. 17-19 with a boundary layer.
#include "flight/control/sliding_mode_altitude.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace fc = flight::control;

namespace {

constexpr double kMass = 0.996, kG = 9.81;

double thrust(const fc::SlidingModeAltitudeGains& g, double z_ref, double z, double vz = 0.0, double roll = 0.0,
              double pitch = 0.0) {
  return fc::sliding_mode_altitude(g, kMass, kG, z_ref, 0.0, 0.0, z, vz, roll, pitch);
}

TEST(SlidingModeAltitude, WeightAtZeroErrorLevel) {
  const fc::SlidingModeAltitudeGains g;
  EXPECT_DOUBLE_EQ(thrust(g, 1.0, 1.0), kMass * kG);
}

TEST(SlidingModeAltitude, MoreThrustBelowReferenceLessAbove) {
  const fc::SlidingModeAltitudeGains g;
  EXPECT_GT(thrust(g, 1.0, 0.8), kMass * kG);
  EXPECT_LT(thrust(g, 1.0, 1.2), kMass * kG);
  // Monotonic in the error.
  EXPECT_GT(thrust(g, 1.0, 0.5), thrust(g, 1.0, 0.8));
}

// Eq. 19 term by term, inside the boundary layer (sat = s1 / boundary).
TEST(SlidingModeAltitude, MatchesEquation19) {
  const fc::SlidingModeAltitudeGains g;  // c1 2, k1 3, eps1 0.3, boundary 0.2
  const double z_ref = 1.0, vz_ref = 0.1, az_ref = 0.05, z = 0.98, vz = 0.12;
  const double e1 = z_ref - z, e2 = vz_ref - vz, s1 = g.c1 * e1 + e2;
  ASSERT_LT(std::abs(s1), g.boundary);
  const double expected = kMass * (g.c1 * e2 + az_ref + g.eps1 * s1 / g.boundary + g.k1 * s1 + kG);
  EXPECT_NEAR(fc::sliding_mode_altitude(g, kMass, kG, z_ref, vz_ref, az_ref, z, vz, 0, 0), expected, 1e-12);
}

// Outside the boundary layer the switching term is the full eps1; boundary 0 is the pure sgn().
TEST(SlidingModeAltitude, SwitchingTermSaturates) {
  fc::SlidingModeAltitudeGains g;
  g.k1 = 0.0;
  g.c1 = 1.0;
  // s1 = e1 = 1 >> boundary: U = m (eps1 + g).
  EXPECT_NEAR(thrust(g, 1.0, 0.0), kMass * (g.eps1 + kG), 1e-12);
  g.boundary = 0.0;
  EXPECT_NEAR(thrust(g, 1.0, 1.0 - 1e-9), kMass * (g.eps1 + g.c1 * 0.0 + kG), 1e-6);
  EXPECT_DOUBLE_EQ(thrust(g, 1.0, 1.0), kMass * kG);  // sgn(0) = 0
}

// Tilted, the vertical component of thrust must still carry the weight: U = m g / (cos phi cos theta).
TEST(SlidingModeAltitude, TiltCompensation) {
  const fc::SlidingModeAltitudeGains g;
  const double roll = 0.3, pitch = -0.2;
  const double u = thrust(g, 1.0, 1.0, 0.0, roll, pitch);
  EXPECT_NEAR(u, kMass * kG / (std::cos(roll) * std::cos(pitch)), 1e-12);
  EXPECT_NEAR(u * std::cos(roll) * std::cos(pitch), kMass * kG, 1e-12);
}

// Near or past 90 deg the factor is capped at max_tilt_compensation (no thrust explosion).
TEST(SlidingModeAltitude, TiltCompensationIsCapped) {
  const fc::SlidingModeAltitudeGains g;  // cap 2
  EXPECT_DOUBLE_EQ(thrust(g, 1.0, 1.0, 0.0, 1.4, 0.0), g.max_tilt_compensation * kMass * kG);
  EXPECT_DOUBLE_EQ(thrust(g, 1.0, 1.0, 0.0, M_PI / 2, 0.0), g.max_tilt_compensation * kMass * kG);
  EXPECT_DOUBLE_EQ(thrust(g, 1.0, 1.0, 0.0, 2.5, 0.0), g.max_tilt_compensation * kMass * kG);
  EXPECT_TRUE(std::isfinite(thrust(g, 1.0, 1.0, 0.0, M_PI / 2, M_PI / 2)));
}

}  // namespace
