#include "flight/model/rigid_body.hpp"

#include <algorithm>
#include <cmath>

namespace flight::model {

RigidBodyPlant::RigidBodyPlant(const VehicleModel& m)
    : m_(m), alloc_(m.allocation()), mass_true_(true_mass(m.effects, m.mass_kg)), gust_rng_(static_cast<uint64_t>(m.effects.wind.seed)) {
  for (int i = 0; i < m_.rotor_count; ++i) spin_[static_cast<size_t>(i)] = alloc_(3, i) >= 0.0 ? 1.0 : -1.0;
}

Eigen::Vector4d RigidBodyPlant::wrench(const std::array<double, kMaxRotors>& w) const {
  Eigen::VectorXd sq(m_.rotor_count);
  for (int i = 0; i < m_.rotor_count; ++i) sq[i] = w[i] * w[i];
  return alloc_ * sq;
}

Eigen::Vector4d RigidBodyPlant::effective_wrench(const std::array<double, kMaxRotors>& w, double z_m) const {
  Eigen::Vector4d u = wrench(w);
  // Thrust scale and ground effect act on every rotor's force: thrust and the torques it makes;
  // the yaw torque comes from rotor drag (k_d) and is left alone.
  const double f = rotor_force_factor(m_.effects, z_m);
  u.head<3>() *= f;
  return u;
}

PlantDerivative RigidBodyPlant::derivative(const PlantState& s,
                                           const std::array<double, kMaxRotors>& cmd) const {
  PlantDerivative d;
  // Rotors first: their acceleration makes the reaction torque of rotor_gyro.
  double w_sum = 0.0, w_sum_rate = 0.0;
  for (int i = 0; i < m_.rotor_count; ++i) {
    const auto ii = static_cast<size_t>(i);
    const double target = command_gain(m_.effects, i, charge_ah_) * cmd[ii];
    d.drotor[ii] = (target - s.rotor_radps[ii]) /
                   rotor_time_constant(m_.effects, m_.motor_time_constant_s, target, s.rotor_radps[ii]);
    w_sum += spin_[ii] * s.rotor_radps[ii];
    w_sum_rate += spin_[ii] * d.drotor[ii];
  }
  const Eigen::Vector4d u = effective_wrench(s.rotor_radps, s.position_m.z());
  const Eigen::Matrix3d r = s.attitude.normalized().toRotationMatrix();
  const Eigen::Vector3d thrust_world = r * Eigen::Vector3d(0, 0, u[0]);
  d.dposition = s.velocity_mps;
  const Eigen::Vector3d air_body = r.transpose() * (s.velocity_mps - mean_wind(m_.effects) - gust_);
  const Eigen::Vector3d drag_world = r * drag_accel_body(m_.effects, air_body, mass_true_);
  d.dvelocity = thrust_world / mass_true_ + drag_world - Eigen::Vector3d(0, 0, m_.gravity_mps2);
  // Euler's equation J w' = tau - w x (J w), with the torques of a centre-of-gravity offset and of
  // the rotors' inertia.
  const Eigen::Vector3d jw = m_.inertia_kgm2.cwiseProduct(s.omega_radps);
  const Eigen::Vector3d tau = u.tail<3>() + cog_offset_torque(m_.effects, u[0]) +
                              rotor_gyro_torque(m_.effects, s.omega_radps, w_sum, w_sum_rate);
  d.domega = (tau - s.omega_radps.cross(jw)).cwiseQuotient(m_.inertia_kgm2);
  // q' = 1/2 q (x) [0, w]
  const Eigen::Quaterniond& q = s.attitude;
  const Eigen::Quaterniond dq = q * Eigen::Quaterniond(0, s.omega_radps.x(), s.omega_radps.y(), s.omega_radps.z());
  d.dattitude = 0.5 * Eigen::Vector4d(dq.w(), dq.x(), dq.y(), dq.z());
  return d;
}

namespace {
PlantState add(const PlantState& s, const PlantDerivative& d, double h) {
  PlantState o = s;
  o.position_m += h * d.dposition;
  o.velocity_mps += h * d.dvelocity;
  o.omega_radps += h * d.domega;
  o.attitude.coeffs() += h * Eigen::Vector4d(d.dattitude[1], d.dattitude[2], d.dattitude[3], d.dattitude[0]);
  for (size_t i = 0; i < s.rotor_radps.size(); ++i) o.rotor_radps[i] += h * d.drotor[i];
  return o;
}
}  // namespace

std::array<double, kMaxRotors> RigidBodyPlant::delayed(const std::array<double, kMaxRotors>& cmd) {
  const double delay = command_delay(m_.effects);
  if (delay <= 0.0) return cmd;
  pending_.emplace_back(t_, cmd);
  // Release, in order, every command that has been on the way for the delay; the newest released
  // one holds until the next is due (zero-order hold, as an ESC does). Before the first one arrives
  // the rotors see no command.
  size_t released = 0;
  while (released < pending_.size() && pending_[released].first <= t_ - delay + 1e-12) ++released;
  if (released > 0) {
    applied_ = pending_[released - 1].second;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(released));
  }
  return applied_;
}

void RigidBodyPlant::step(double dt, const std::array<double, kMaxRotors>& command) {
  std::array<double, kMaxRotors> cmd{};
  for (int i = 0; i < m_.rotor_count; ++i)
    cmd[i] = std::isfinite(command[i])
                 ? std::clamp(command[i], m_.rotor_speed_min_radps, m_.rotor_speed_max_radps)
                 : 0.0;
  cmd = delayed(cmd);
  update_gust(dt);
  const std::array<double, kMaxRotors> w_before = s_.rotor_radps;
  const PlantDerivative k1 = derivative(s_, cmd);
  const PlantDerivative k2 = derivative(add(s_, k1, dt / 2), cmd);
  const PlantDerivative k3 = derivative(add(s_, k2, dt / 2), cmd);
  const PlantDerivative k4 = derivative(add(s_, k3, dt), cmd);
  PlantState n = s_;
  n.position_m += dt / 6 * (k1.dposition + 2 * k2.dposition + 2 * k3.dposition + k4.dposition);
  n.velocity_mps += dt / 6 * (k1.dvelocity + 2 * k2.dvelocity + 2 * k3.dvelocity + k4.dvelocity);
  n.omega_radps += dt / 6 * (k1.domega + 2 * k2.domega + 2 * k3.domega + k4.domega);
  const Eigen::Vector4d dq = dt / 6 * (k1.dattitude + 2 * k2.dattitude + 2 * k3.dattitude + k4.dattitude);
  n.attitude.coeffs() += Eigen::Vector4d(dq[1], dq[2], dq[3], dq[0]);
  n.attitude.normalize();
  for (int i = 0; i < m_.rotor_count; ++i)
    n.rotor_radps[i] += dt / 6 * (k1.drotor[i] + 2 * k2.drotor[i] + 2 * k3.drotor[i] + k4.drotor[i]);
  accel_world_ = (n.velocity_mps - s_.velocity_mps) / dt;
  // The charge changes slowly: the trapezoid over the step is plenty.
  charge_ah_ += 0.5 * dt *
                (battery_current_ah_per_s(m_.effects, m_.k_drag, w_before.data(), m_.rotor_count) +
                 battery_current_ah_per_s(m_.effects, m_.k_drag, n.rotor_radps.data(), m_.rotor_count));
  s_ = n;
  t_ += dt;
  apply_ground_contact();
}

void RigidBodyPlant::update_gust(double dt) {
  const Wind& w = m_.effects.wind;
  if (!w.enabled || !(w.gust_mps > 0.0)) return;
  // Exact discretisation of the first-order Gauss-Markov process: stationary deviation gust_mps.
  const double a = std::exp(-dt / std::max(w.gust_time_s, 1e-3));
  const double b = w.gust_mps * std::sqrt(1.0 - a * a);
  for (int i = 0; i < 3; ++i) gust_[i] = a * gust_[i] + b * gust_noise_(gust_rng_);
}

void RigidBodyPlant::apply_ground_contact() {
  if (s_.position_m.z() > 0.0) {
    landed_ = false;
    return;
  }
  // The ground is rigid and absorbs the impact: the vehicle rests at z = 0, level in roll and pitch.
  const double impact = -s_.velocity_mps.z();
  const Eigen::Vector3d body_z = s_.attitude * Eigen::Vector3d::UnitZ();
  const double tilt = std::acos(std::clamp(body_z.z(), -1.0, 1.0));
  if (!landed_ && (impact > crash_speed_mps || tilt > crash_tilt_rad)) crashed_ = true;
  s_.position_m.z() = 0.0;
  const Eigen::Vector3d thrust_world =
      s_.attitude * Eigen::Vector3d(0, 0, effective_wrench(s_.rotor_radps, s_.position_m.z())[0]);
  const bool pushed_up = thrust_world.z() > mass_true_ * m_.gravity_mps2;
  if (!pushed_up) {
    const double yaw = std::atan2(2 * (s_.attitude.w() * s_.attitude.z() + s_.attitude.x() * s_.attitude.y()),
                                  1 - 2 * (s_.attitude.y() * s_.attitude.y() + s_.attitude.z() * s_.attitude.z()));
    s_.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    s_.velocity_mps.setZero();
    s_.omega_radps.setZero();
    accel_world_.setZero();
    landed_ = true;
  } else {
    s_.velocity_mps.z() = std::max(0.0, s_.velocity_mps.z());
    landed_ = false;
  }
}

Eigen::Vector3d RigidBodyPlant::specific_force() const {
  const Eigen::Vector3d f_world = accel_world_ + Eigen::Vector3d(0, 0, m_.gravity_mps2);
  return s_.attitude.conjugate() * f_world;
}

}  // namespace flight::model
