// Ziegler-Nichols ultimate-gain table: the P and PI rows, the default (PID), and parse_zn_type.
// The PID row with the seed's numbers is in papers_zn_test.cpp.
#include "flight/control/ziegler_nichols.hpp"

#include <gtest/gtest.h>

namespace fc = flight::control;

namespace {

TEST(ZieglerNichols, PRow) {
  const auto g = fc::ziegler_nichols(2.0, 3.0, fc::ZnType::p);
  EXPECT_DOUBLE_EQ(g.kp, 1.0);  // 0.5 Kcr
  EXPECT_EQ(g.ti_s, 0.0);       // no integral action
  EXPECT_EQ(g.td_s, 0.0);
}

TEST(ZieglerNichols, PIRow) {
  const auto g = fc::ziegler_nichols(2.0, 3.0, fc::ZnType::pi);
  EXPECT_DOUBLE_EQ(g.kp, 0.9);   // 0.45 Kcr
  EXPECT_DOUBLE_EQ(g.ti_s, 2.5); // Tcr / 1.2
  EXPECT_EQ(g.td_s, 0.0);
}

TEST(ZieglerNichols, DefaultIsPidRow) {
  const auto g = fc::ziegler_nichols(2.0, 3.0);
  EXPECT_DOUBLE_EQ(g.kp, 1.2);    // 0.6 Kcr
  EXPECT_DOUBLE_EQ(g.ti_s, 1.5);  // Tcr / 2
  EXPECT_DOUBLE_EQ(g.td_s, 0.375);  // Tcr / 8
}

TEST(ZieglerNichols, ParseType) {
  fc::ZnType t = fc::ZnType::pid;
  EXPECT_TRUE(fc::parse_zn_type("p", t));
  EXPECT_EQ(t, fc::ZnType::p);
  EXPECT_TRUE(fc::parse_zn_type("pi", t));
  EXPECT_EQ(t, fc::ZnType::pi);
  EXPECT_TRUE(fc::parse_zn_type("pid", t));
  EXPECT_EQ(t, fc::ZnType::pid);
  t = fc::ZnType::pi;
  EXPECT_FALSE(fc::parse_zn_type("PID ", t));
  EXPECT_FALSE(fc::parse_zn_type("", t));
  EXPECT_EQ(t, fc::ZnType::pi);  // untouched on failure
}

}  // namespace
