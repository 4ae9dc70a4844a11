#pragma once
// The controller flightd flies when it no longer trusts the plugin (an envelope breach, output no
// flight justifies, a step too slow): compiled into flightd, designed from the model file alone,
// never loaded. It is deliberately plain and gentle, so that nothing a plugin or its parameters
// did can change it:
//
//   position P -> velocity reference (limited)  -> velocity P -> acceleration (tilt limited)
//   acceleration + gravity -> thrust vector: thrust along the body z axis, desired attitude with
//   the reference yaw; attitude error on SO(3) (the geometric form, valid at any tilt, so that a
//   breach at 60 degrees is recovered as well as one at 5) -> body rate reference -> rate P,
//   times the model's inertia, plus the gyroscopic term w x J w.
//
// The loop bandwidths are those of pid_cascade's defaults (seed 000's cascade) and the gains are
// physical (1/s), so that the same numbers mean the same response on any airframe the model file
// describes. A small integral on the height error takes up a mass the model does not know.
// No allocation, no state beyond the integral: [rt].
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "flight/model/vehicle_model.hpp"

namespace flight::daemon {

struct FallbackGains {
  double position = 1.0;       // 1/s
  double velocity = 2.5;       // 1/s
  double height_integral = 0.5;  // 1/s^2
  double attitude = 6.0;       // 1/s
  double rate = 20.0;          // 1/s
  double max_speed_mps = 1.5;  // horizontal
  double max_climb_mps = 1.0;
  double max_tilt_rad = 0.35;
  double max_rate_radps = 4.0;
};

class FallbackController {
 public:
  explicit FallbackController(const model::VehicleModel& m, const FallbackGains& g = {});
  void reset() { height_integral_ = 0.0; }
  // World ENU position, velocity; body->world attitude; body rates; reference position, velocity
  // and yaw. Returns [thrust N, torque x, y, z N m] for the mixer.
  std::array<double, 4> step(const Eigen::Vector3d& pos, const Eigen::Vector3d& vel, const Eigen::Quaterniond& q,
                             const Eigen::Vector3d& omega, const Eigen::Vector3d& ref_pos, const Eigen::Vector3d& ref_vel,
                             double ref_yaw, double dt);

 private:
  double mass_, gravity_;
  Eigen::Vector3d inertia_;
  FallbackGains g_;
  double height_integral_ = 0.0;
};

}  // namespace flight::daemon
