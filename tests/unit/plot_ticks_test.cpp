// The plots' tick values and labels (lib/plot): round values a reader can read the scale from, as
// many decimals as the step needs, never "-0".
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "flight/plot/svg.hpp"

using flight::plot::nice_ticks;
using flight::plot::tick_label;

TEST(PlotTicks, AFlightsTimeAxisTicksAtRoundSeconds) {
  // The demo's 0 .. 21.87 s axis used to be labelled 0, 5.47, 10.93, 16.4, 21.87.
  EXPECT_EQ(nice_ticks(0.0, 21.87), (std::vector<double>{0, 5, 10, 15, 20}));
  EXPECT_EQ(nice_ticks(-1.3, 56.2), (std::vector<double>{0, 10, 20, 30, 40, 50}));
}

TEST(PlotTicks, ASubMillimetreRangeGetsDecimalsAndNoMinusZero) {
  // y of a flight along x: -0.3 .. +0.4 mm. Labels used to read 0, 0, 0, -0, -0.
  const auto t = nice_ticks(-0.0003, 0.0004);
  ASSERT_GE(t.size(), 3u);
  std::vector<std::string> labels;
  for (double v : t) labels.push_back(tick_label(v, t[1] - t[0]));
  EXPECT_EQ(labels, (std::vector<std::string>{"-0.0002", "0.0000", "0.0002", "0.0004"}));
  for (const auto& l : labels) EXPECT_NE(l, "-0.0000");
}

TEST(PlotTicks, TicksStayInsideTheRangeAndZeroIsATickWhenInside) {
  for (auto [lo, hi] : std::vector<std::pair<double, double>>{{-2.2, 3.7}, {0.013, 0.017}, {-1e-9, 1e-9}, {990, 1010}}) {
    const auto t = nice_ticks(lo, hi);
    ASSERT_GE(t.size(), 2u) << lo << " .. " << hi;
    EXPECT_GE(t.front(), lo - 1e-12);
    EXPECT_LE(t.back(), hi + 1e-12);
    EXPECT_LE(t.size(), 11u);
    if (lo < 0 && hi > 0) EXPECT_NE(std::find(t.begin(), t.end(), 0.0), t.end()) << lo << " .. " << hi;
  }
  EXPECT_TRUE(nice_ticks(1.0, 1.0).empty());
  EXPECT_TRUE(nice_ticks(0.0, std::numeric_limits<double>::infinity()).empty());
}

TEST(PlotTicks, LabelsHaveTheDecimalsTheStepNeeds) {
  EXPECT_EQ(tick_label(20.0, 10.0), "20");
  EXPECT_EQ(tick_label(0.5, 0.5), "0.5");
  EXPECT_EQ(tick_label(-0.25, 0.05), "-0.25");
  EXPECT_EQ(tick_label(-1e-17, 0.2), "0.0");
}
