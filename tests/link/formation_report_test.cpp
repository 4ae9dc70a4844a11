// min_separation (services/sitl/formation_report.hpp): the smallest distance between any two
// vehicles, when, between whom, and how long it stayed under the safety distance.
#include <cmath>

#include <gtest/gtest.h>

#include "formation_report.hpp"

using flight::sitl::TruthPoint;

namespace {
// A vehicle standing at y0 for 10 s at 100 Hz, then moving by dy(t).
template <typename F>
std::vector<TruthPoint> track(double y0, F dy) {
  std::vector<TruthPoint> t;
  for (int k = 0; k <= 1000; ++k) {
    const double s = k * 0.01;
    t.push_back({static_cast<int64_t>(k) * 10'000'000, {0.0, y0 + dy(s), 1.0}});
  }
  return t;
}
}  // namespace

TEST(FormationReport, SmallestDistanceOfAnyPairAndWhen) {
  const auto a = track(0.0, [](double s) { return s > 5 && s < 6 ? 0.8 * (1 - std::abs(s - 5.5) * 2) : 0.0; });
  const auto b = track(2.0, [](double) { return 0.0; });
  const auto c = track(4.0, [](double) { return 0.0; });
  const auto sep = flight::sitl::min_separation({&a, &b, &c}, 1.5);
  EXPECT_NEAR(sep.min_m, 1.2, 1e-9);  // a reached 0.8 m towards b at 5.5 s
  EXPECT_EQ(sep.stamp_ns, 5'500'000'000);
  EXPECT_EQ(sep.a, 0);
  EXPECT_EQ(sep.b, 1);
  // Under 1.5 m while a was more than 0.5 m out: 5.3125 .. 5.6875 s.
  EXPECT_NEAR(sep.below_s, 0.375, 0.02);
  EXPECT_FALSE(sep.series.empty());
  EXPECT_LT(sep.series.size(), 120u);  // about 10 Hz
}

TEST(FormationReport, OneVehicleHasNoSeparation) {
  const auto a = track(0.0, [](double) { return 0.0; });
  const auto sep = flight::sitl::min_separation({&a}, 1.0);
  EXPECT_EQ(sep.a, -1);
}
