#include "fallback_controller.hpp"

#include <algorithm>
#include <cmath>

namespace flight::daemon {

namespace {

// Scales v down so that its norm is at most limit.
Eigen::Vector2d limit_norm(const Eigen::Vector2d& v, double limit) {
  const double n = v.norm();
  return n > limit ? Eigen::Vector2d(v * (limit / n)) : v;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& s) { return {s(2, 1), s(0, 2), s(1, 0)}; }

}  // namespace

FallbackController::FallbackController(const model::VehicleModel& m, const FallbackGains& g)
    : mass_(m.mass_kg), gravity_(m.gravity_mps2), inertia_(m.inertia_kgm2), g_(g) {}

std::array<double, 4> FallbackController::step(const Eigen::Vector3d& pos, const Eigen::Vector3d& vel,
                                               const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                               const Eigen::Vector3d& ref_pos, const Eigen::Vector3d& ref_vel,
                                               double ref_yaw, double dt) {
  const Eigen::Vector3d e = ref_pos - pos;
  // Velocity reference: the reference's own velocity plus a limited pull toward its position.
  Eigen::Vector3d v_ref;
  v_ref.head<2>() = limit_norm(g_.position * e.head<2>(), g_.max_speed_mps) + ref_vel.head<2>();
  v_ref.z() = std::clamp(g_.position * e.z(), -g_.max_climb_mps, g_.max_climb_mps) + ref_vel.z();

  // Wound up only while the vehicle is close to its height, so that a long climb back into the
  // fence does not leave an integral to overshoot with.
  if (std::abs(e.z()) < 0.5) height_integral_ += g_.height_integral * e.z() * dt;
  height_integral_ = std::clamp(height_integral_, -0.2 * gravity_, 0.2 * gravity_);

  Eigen::Vector3d acc;
  acc.head<2>() = limit_norm(g_.velocity * (v_ref.head<2>() - vel.head<2>()), gravity_ * std::tan(g_.max_tilt_rad));
  acc.z() = std::clamp(g_.velocity * (v_ref.z() - vel.z()) + height_integral_, -0.5 * gravity_, 0.5 * gravity_);
  const Eigen::Vector3d force = mass_ * (acc + Eigen::Vector3d(0, 0, gravity_));

  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double thrust = std::max(0.0, force.dot(r.col(2)));

  // Desired attitude: body z along the force, body x as near the reference heading as it allows.
  const Eigen::Vector3d b3 = force.normalized();
  const Eigen::Vector3d heading(std::cos(ref_yaw), std::sin(ref_yaw), 0.0);
  Eigen::Vector3d b2 = b3.cross(heading);
  if (b2.norm() < 1e-6) b2 = b3.cross(Eigen::Vector3d::UnitX());
  b2.normalize();
  Eigen::Matrix3d rd;
  rd.col(0) = b2.cross(b3);
  rd.col(1) = b2;
  rd.col(2) = b3;
  const Eigen::Vector3d e_r = 0.5 * vee(rd.transpose() * r - r.transpose() * rd);

  Eigen::Vector3d rate_ref = -g_.attitude * e_r;
  for (int i = 0; i < 3; ++i) rate_ref[i] = std::clamp(rate_ref[i], -g_.max_rate_radps, g_.max_rate_radps);
  const Eigen::Vector3d j_omega = inertia_.cwiseProduct(omega);
  const Eigen::Vector3d torque = inertia_.cwiseProduct(g_.rate * (rate_ref - omega)) + omega.cross(j_omega);
  return {thrust, torque.x(), torque.y(), torque.z()};
}

}  // namespace flight::daemon
