// Euler ZYX extraction and angle wrapping used by the controllers.
#include "flight/control/attitude.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace fc = flight::control;

namespace {

Eigen::Quaterniond zyx(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

TEST(Attitude, EulerZyxRecoversAngles) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.9})
    for (double pitch : {-1.4, -0.3, 0.0, 0.7, 1.4})
      for (double roll : {-3.0, -0.2, 0.0, 1.0, 3.0}) {
        const auto e = fc::euler_zyx(zyx(yaw, pitch, roll));
        EXPECT_NEAR(e.yaw, yaw, 1e-9);
        EXPECT_NEAR(e.pitch, pitch, 1e-9);
        EXPECT_NEAR(e.roll, roll, 1e-9);
      }
}

// At gimbal lock the asin argument can round past 1; the clamp keeps pitch finite.
TEST(Attitude, EulerZyxFiniteAtGimbalLock) {
  const auto e = fc::euler_zyx(zyx(0.3, M_PI / 2, 0.0));
  EXPECT_NEAR(e.pitch, M_PI / 2, 1e-6);
  EXPECT_TRUE(std::isfinite(e.roll) && std::isfinite(e.yaw));
}

TEST(Attitude, WrapPi) {
  EXPECT_NEAR(fc::wrap_pi(1.5 * M_PI), -0.5 * M_PI, 1e-12);
  EXPECT_NEAR(fc::wrap_pi(-1.5 * M_PI), 0.5 * M_PI, 1e-12);
  EXPECT_NEAR(fc::wrap_pi(7.0), 7.0 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(fc::wrap_pi(0.25), 0.25, 1e-15);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = fc::wrap_pi(a);
    EXPECT_LE(std::abs(w), M_PI);
    EXPECT_NEAR(std::remainder(w - a, 2 * M_PI), 0.0, 1e-12);
  }
}

}  // namespace
