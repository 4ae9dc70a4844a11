// flight-ground's reference (services/ground/ground_pattern.hpp): at rest until start_after,
// then along the direction at the given speed with the sine sideways; its velocity is the
// derivative of its position (flightd extrapolates with it over the link's delay).
#include <gtest/gtest.h>

#include <cmath>

#include "ground_pattern.hpp"

using flight::ground::check_pattern;
using flight::ground::GroundPattern;
using flight::ground::PatternConfig;

TEST(GroundPattern, RestsThenMovesAlongTheDirectionWithTheSineSideways) {
  PatternConfig c;
  c.kind = PatternConfig::sine;
  c.start_m = {1, 2, 1};
  c.direction = {0, 2};  // +y, normalised
  c.speed_mps = 1.5;
  c.amplitude_m = 0.5;
  c.period_s = 4.0;
  c.start_after_s = 3.0;
  const GroundPattern p(c);
  const auto r0 = p.at(2.9);
  EXPECT_EQ(r0.position_m, c.start_m);
  EXPECT_EQ(r0.velocity_mps[1], 0.0);
  const auto r = p.at(3.0 + 1.0);  // a quarter period in: the sine at its peak, to the left (-x)
  EXPECT_NEAR(r.position_m[1], 2 + 1.5, 1e-9);
  EXPECT_NEAR(r.position_m[0], 1 - 0.5, 1e-9);
  EXPECT_NEAR(r.position_m[2], 1.0, 1e-12);
  for (double t : {3.3, 4.7, 6.1, 9.9}) {
    const double h = 1e-5;
    const auto a = p.at(t - h), b = p.at(t + h), m = p.at(t);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR((b.position_m[i] - a.position_m[i]) / (2 * h), m.velocity_mps[i], 1e-5) << t << " " << i;
  }
}

TEST(GroundPattern, LineHasNoSidewaysPartAndBadPatternsAreRefused) {
  PatternConfig c;
  c.kind = PatternConfig::line;
  const auto r = GroundPattern(c).at(2.0);
  EXPECT_NEAR(r.position_m[0], 2.0, 1e-12);
  EXPECT_EQ(r.position_m[1], 0.0);
  EXPECT_EQ(check_pattern(c), "");
  c.direction = {0, 0};
  EXPECT_NE(check_pattern(c), "");
  c.direction = {1, 0};
  c.speed_mps = std::nan("");
  EXPECT_NE(check_pattern(c), "");
}
