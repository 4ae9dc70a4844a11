#include "flight/control/position_cascade.hpp"

#include <algorithm>
#include <cmath>

namespace flight::control {

PositionCascade::PositionCascade(const PositionCascadeGains& g) : g_(g) {
  g_.position.output_limit = g_.max_speed_mps;
  g_.position.integral_limit = 0.5 * g_.max_speed_mps;
  g_.speed.output_limit = g_.max_tilt_rad;
  g_.speed.integral_limit = 0.5 * g_.max_tilt_rad;
  pos_x_ = pos_y_ = Pid(g_.position);
  spd_fwd_ = spd_left_ = Pid(g_.speed);
  ff_ = FlatFeedforward(g_.gravity_mps2, g_.max_tilt_rad);
}

TiltReference PositionCascade::update(const Eigen::Vector3d& pos, const Eigen::Vector3d& vel,
                                      const Eigen::Vector3d& ref_pos, const Eigen::Vector3d& ref_vel,
                                      const Eigen::Vector3d& ref_acc, double yaw, double dt) {
  const Eigen::Vector3d ep = ref_pos - pos;
  Eigen::Vector2d vref(pos_x_.update(ep.x(), ref_vel.x() - vel.x(), dt) + ref_vel.x(),
                       pos_y_.update(ep.y(), ref_vel.y() - vel.y(), dt) + ref_vel.y());
  if (vref.norm() > g_.max_speed_mps) vref *= g_.max_speed_mps / vref.norm();

  if (!have_prev_vel_) {
    prev_vel_ = vel.head<2>();
    have_prev_vel_ = true;
  }
  const double alpha = dt / (g_.accel_filter_s + dt);
  accel_est_ += alpha * ((vel.head<2>() - prev_vel_) / std::max(dt, 1e-6) - accel_est_);
  prev_vel_ = vel.head<2>();

  // The tilt acts along the body's heading, so the speed loop runs in the heading frame.
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector2d evw = vref - vel.head<2>();
  const Eigen::Vector2d eaw = ref_acc.head<2>() - accel_est_;
  const double ev_fwd = cy * evw.x() + sy * evw.y(), ev_left = -sy * evw.x() + cy * evw.y();
  const double ea_fwd = cy * eaw.x() + sy * eaw.y(), ea_left = -sy * eaw.x() + cy * eaw.y();
  const FlatTilt ff = g_.acceleration_feedforward ? ff_.update(ref_acc, yaw, dt) : FlatTilt{};
  TiltReference t;
  t.pitch = std::clamp(spd_fwd_.update(ev_fwd, ea_fwd, dt) + ff.pitch, -g_.max_tilt_rad, g_.max_tilt_rad);
  t.roll = std::clamp(-spd_left_.update(ev_left, ea_left, dt) + ff.roll, -g_.max_tilt_rad, g_.max_tilt_rad);
  t.roll_rate = ff.roll_rate;
  t.pitch_rate = ff.pitch_rate;
  return t;
}

void PositionCascade::preset(const TiltReference& current, const Eigen::Vector3d& vel, const Eigen::Vector3d& ref_acc,
                             double yaw) {
  reset();
  FlatTilt ff;
  if (g_.acceleration_feedforward) ff = ff_.preset(ref_acc, yaw);
  spd_fwd_.preset(current.pitch - ff.pitch, 0.0, 0.0);
  spd_left_.preset(-(current.roll - ff.roll), 0.0, 0.0);
  prev_vel_ = vel.head<2>();
  have_prev_vel_ = true;
}

void PositionCascade::reset() {
  pos_x_.reset();
  pos_y_.reset();
  spd_fwd_.reset();
  spd_left_.reset();
  accel_est_.setZero();
  have_prev_vel_ = false;
  ff_.reset();
}

}  // namespace flight::control
