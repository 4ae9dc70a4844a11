#pragma once
// The tilt a multirotor needs to fly its reference's acceleration, and how fast that tilt changes
// (differential flatness: the thrust points along a_ref + g z). A cascade that reaches the tilt
// only through its velocity error follows a curved path late by the lag of every loop inside;
// feeding the tilt forward removes the position and speed loops' share of that lag, and feeding
// its rate forward to the body-rate reference removes the attitude loop's. On a 0.5 m circle at
// 0.52 m/s this is the difference between lagging the reference by 8-18 cm and by about 1 cm.
//
// The reference's jerk is not in the plugin input, so the tilt rate is a filtered difference of
// successive tilts: the mission's references are smooth, and where one jumps (a new item) the
// filter and the rate limit keep the attitude loop from being kicked. No allocation.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace flight::control {

struct FlatTilt {
  double roll = 0.0, pitch = 0.0;            // rad, FLU: positive roll tilts thrust toward -y
  double roll_rate = 0.0, pitch_rate = 0.0;  // rad/s, the Euler angles' rates (small angles: p, q)
};

class FlatFeedforward {
 public:
  FlatFeedforward() = default;
  // rate_filter_s: time constant of the tilt difference; max_rate_radps bounds the rate fed forward.
  FlatFeedforward(double gravity_mps2, double max_tilt_rad, double rate_filter_s = 0.03, double max_rate_radps = 1.0)
      : g_(gravity_mps2), max_tilt_(max_tilt_rad), tau_(rate_filter_s), max_rate_(max_rate_radps) {}

  // ref_acc: the reference's acceleration, world ENU; yaw: the body's heading.
  FlatTilt update(const Eigen::Vector3d& ref_acc, double yaw, double dt) {
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    const double fwd = cy * ref_acc.x() + sy * ref_acc.y(), left = -sy * ref_acc.x() + cy * ref_acc.y();
    const double up = std::max(0.1 * g_, g_ + ref_acc.z());  // never ask for thrust pointing down
    FlatTilt t;
    t.pitch = std::clamp(std::atan2(fwd, up), -max_tilt_, max_tilt_);
    t.roll = std::clamp(std::atan2(-left, std::hypot(fwd, up)), -max_tilt_, max_tilt_);
    if (have_prev_ && dt > 0.0) {
      const double a = dt / (tau_ + dt);
      rate_roll_ += a * ((t.roll - prev_.roll) / dt - rate_roll_);
      rate_pitch_ += a * ((t.pitch - prev_.pitch) / dt - rate_pitch_);
    }
    have_prev_ = true;
    prev_ = t;
    t.roll_rate = std::clamp(rate_roll_, -max_rate_, max_rate_);
    t.pitch_rate = std::clamp(rate_pitch_, -max_rate_, max_rate_);
    return t;
  }

  // Bumpless: start from the reference's tilt as it is, with no rate (a switch or arming must not
  // see a difference against zero as a jump).
  FlatTilt preset(const Eigen::Vector3d& ref_acc, double yaw) {
    reset();
    return update(ref_acc, yaw, 0.0);
  }
  void reset() {
    have_prev_ = false;
    rate_roll_ = rate_pitch_ = 0.0;
  }

 private:
  double g_ = 9.81, max_tilt_ = 0.35, tau_ = 0.03, max_rate_ = 1.0;
  bool have_prev_ = false;
  FlatTilt prev_;
  double rate_roll_ = 0.0, rate_pitch_ = 0.0;
};

}  // namespace flight::control
