// Seed 000, section IV: Ziegler-Nichols on the speed loop, Kcr = 0.4, Tcr = 2.5, prints
// Kps = 0.24, Tis = 1.25, Tds = 0.31 (0.3125 rounded to two decimals).
#include "flight/control/ziegler_nichols.hpp"

#include <gtest/gtest.h>

namespace fc = flight::control;

TEST(PapersSeed000, ZieglerNicholsSpeedLoopGains) {
  const fc::ZnGains g = fc::ziegler_nichols(0.4, 2.5);
  EXPECT_NEAR(g.kp, 0.24, 1e-12);
  EXPECT_NEAR(g.ti_s, 1.25, 1e-12);
  EXPECT_NEAR(g.td_s, 0.3125, 1e-12);
  // What the paper prints, to the paper's two decimals.
  EXPECT_NEAR(g.td_s, 0.31, 0.005);
}
