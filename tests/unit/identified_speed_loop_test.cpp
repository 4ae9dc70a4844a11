// Seed 000's speed-loop design from identified transfer functions: the model's ultimate point and
// the Ziegler-Nichols gains it gives, and refusals.
#include "flight/control/identified_speed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <stdexcept>

namespace fc = flight::control;

namespace {

TEST(IdentifiedSpeedLoop, ThePapersTransferFunctionsGiveTheirUltimatePoint) {
  const fc::IdentifiedSpeedLoop l;  // Tables I-II, Krp 10, Kap 12
  const fc::IdentifiedDesign d = fc::design_speed_pid(l);
  ASSERT_TRUE(d.ultimate.found);
  EXPECT_NEAR(d.ultimate.gain, 0.337, 0.002);
  EXPECT_NEAR(d.ultimate.period_s, 2.68, 0.01);
  // At the ultimate point the open loop is -1/Kcr: gain and phase checked independently.
  const double w = 2.0 * M_PI / d.ultimate.period_s;
  const std::complex<double> g =
      fc::evaluate(fc::speed_plant(l), {0.0, w}) * std::exp(std::complex<double>(0.0, -w * l.stf_delay_s));
  EXPECT_NEAR(std::abs(g) * d.ultimate.gain, 1.0, 1e-3);
  EXPECT_NEAR(std::abs(std::arg(g)), M_PI, 1e-3);
  EXPECT_NEAR(d.gains.kp, 0.6 * d.ultimate.gain, 1e-12);
  EXPECT_NEAR(d.gains.ti_s, d.ultimate.period_s / 2.0, 1e-12);
  EXPECT_NEAR(d.gains.td_s, d.ultimate.period_s / 8.0, 1e-12);
}

TEST(IdentifiedSpeedLoop, AttitudeLoopHasUnitGainAtRest) {
  const fc::TransferFunction a = fc::attitude_closed_loop(fc::IdentifiedSpeedLoop{});
  EXPECT_NEAR(std::abs(fc::evaluate(a, {0.0, 0.0})), 1.0, 1e-12);
}

TEST(IdentifiedSpeedLoop, UnusableNumbersAreRefused) {
  fc::IdentifiedSpeedLoop l;
  l.stf_gain = -1.0;
  EXPECT_THROW(fc::design_speed_pid(l), std::invalid_argument);
  l = {};
  l.stf_delay_s = std::nan("");
  EXPECT_THROW(fc::design_speed_pid(l), std::invalid_argument);
  l = {};
  l.kap = 0.0;
  EXPECT_THROW(fc::design_speed_pid(l), std::invalid_argument);
}

}  // namespace
