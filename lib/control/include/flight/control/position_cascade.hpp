#pragma once
// Horizontal outer loops of a multirotor cascade, the shape of seed 000 eq. 15: a position PID
// gives a velocity reference (plus the reference's own velocity), a speed PID in the heading
// frame gives the tilt references that an attitude loop then follows. The physics closes the
// loop from tilt to acceleration (a = g tan(tilt)), so the same gains mean the same bandwidth on
// any airframe. Used by controllers whose inner loops differ (lpf_pid); no allocation.
#include <Eigen/Core>

#include "flight/control/flat_feedforward.hpp"
#include "flight/control/pid.hpp"

namespace flight::control {

struct PositionCascadeGains {
  PidGains position{0.9, std::numeric_limits<double>::infinity(), 0.0, std::numeric_limits<double>::infinity(), 2.0};
  PidGains speed{0.45, 3.0, 0.15, std::numeric_limits<double>::infinity(), 0.35};
  double max_speed_mps = 2.0;
  double max_tilt_rad = 0.35;
  // The speed loop's derivative needs the acceleration, which the estimate does not carry: a
  // first-order filtered difference of the measured velocity with this time constant.
  double accel_filter_s = 0.05;
  // Ours, not in seed 000: the tilt and tilt rate that fly the reference's acceleration
  // (flat_feedforward.hpp); gravity is the model's.
  bool acceleration_feedforward = true;
  double gravity_mps2 = 9.81;
};

struct TiltReference {
  double roll = 0.0;   // FLU: positive roll tilts the thrust toward -y
  double pitch = 0.0;  // positive pitch tilts the thrust toward +x
  // The part of the tilts' rate that the reference's acceleration asks for (feed-forward for the
  // attitude loop); 0 without acceleration feed-forward.
  double roll_rate = 0.0, pitch_rate = 0.0;
};

class PositionCascade {
 public:
  PositionCascade() = default;
  // Limits are applied to the gains here (output and integral bounds from max_speed, max_tilt).
  explicit PositionCascade(const PositionCascadeGains& g);

  // World ENU position, velocity, reference position, velocity, acceleration; yaw of the body.
  TiltReference update(const Eigen::Vector3d& pos, const Eigen::Vector3d& vel, const Eigen::Vector3d& ref_pos,
                       const Eigen::Vector3d& ref_vel, const Eigen::Vector3d& ref_acc, double yaw, double dt);

  // Bumpless: the speed integrators take the tilt the vehicle has (less the feed-forward of
  // ref_acc), so the attitude loop is not asked for a sudden change; the position integrators
  // start empty.
  void preset(const TiltReference& current, const Eigen::Vector3d& vel, const Eigen::Vector3d& ref_acc = {0, 0, 0},
              double yaw = 0.0);
  void reset();

 private:
  PositionCascadeGains g_;
  Pid pos_x_, pos_y_, spd_fwd_, spd_left_;
  Eigen::Vector2d prev_vel_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d accel_est_ = Eigen::Vector2d::Zero();
  bool have_prev_vel_ = false;
  FlatFeedforward ff_;
};

}  // namespace flight::control
