#pragma once
// Small helpers shared by the controllers: Euler angles (ZYX: yaw, pitch, roll, the convention of
// seed 000 eq. 1 and seed 004) and angle wrapping.
#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>

namespace flight::control {

struct Euler {
  double roll, pitch, yaw;
};

inline Euler euler_zyx(const Eigen::Quaterniond& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  Euler e;
  e.roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  e.pitch = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
  e.yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
  return e;
}

inline double wrap_pi(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

}  // namespace flight::control
