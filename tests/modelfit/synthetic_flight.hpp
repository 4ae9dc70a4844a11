#pragma once
// Synthetic recordings for flight-fit's tests: the truth plant (RigidBodyPlant with the effects of
// the truth model) flown closed loop by a small geometric controller designed on the nominal model
// (so it knows nothing of the effects and, with its integrator, hides some of them), recorded at
// the step rate with sensor noise. The flight takes off, hovers low, flies a Lissajous figure with
// altitude changes, comes back down, hovers low again and lands; a held random torque dither keeps
// the rotor commands moving.
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "flight/model/mixer.hpp"
#include "flight/model/rigid_body.hpp"
#include "flight_log.hpp"

namespace flight::modelfit::test {

struct SyntheticOptions {
  double duration_s = 40.0;
  double step_hz = 500.0;
  int substeps = 2;
  double low_hover_m = 0.12;    // take-off and landing hover height
  double cruise_m = 1.0;
  double speed_scale = 1.0;     // Lissajous amplitude multiplier
  double velocity_noise = 0.001;  // m/s per sample
  double omega_noise = 0.0005;    // rad/s
  double speed_noise = 0.5;       // rad/s
  double position_noise = 0.0005; // m
  bool record_speeds = true;
  // The IMU as flight-sim publishes it: the plant's specific force over its last physics step and
  // its body rates, each with white noise (flight-sim's defaults) and a constant bias. Off, the
  // log and its noise draws are what they were before the IMU was recorded.
  bool record_imu = false;
  double accel_noise = 0.02;  // m/s^2
  double gyro_noise = 0.002;  // rad/s
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero(), gyro_bias = Eigen::Vector3d::Zero();
  uint64_t seed = 1;
};

struct Reference {
  Eigen::Vector3d p, v, a;
};

inline double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

inline Reference reference(double t, const SyntheticOptions& o) {
  const double T = o.duration_s;
  // Altitude profile: 0 -> low hover (1..3 s) -> cruise (from 5 s) ... cruise -> low hover -> ground.
  auto zprof = [&](double s) {
    if (s < 1.0) return o.low_hover_m * smoothstep(s);
    if (s < 3.0) return o.low_hover_m;
    if (s < 5.0) return o.low_hover_m + (o.cruise_m - o.low_hover_m) * smoothstep((s - 3.0) / 2.0);
    if (s < T - 5.0) return o.cruise_m + 0.4 * std::sin(2 * M_PI * 0.23 * (s - 5.0)) * smoothstep((s - 5.0) / 2.0) *
                                             smoothstep((T - 5.0 - s) / 2.0);
    if (s < T - 3.0) return o.low_hover_m + (o.cruise_m - o.low_hover_m) * smoothstep((T - 3.0 - s) / 2.0);
    if (s < T - 1.0) return o.low_hover_m;
    return o.low_hover_m * smoothstep(T - s);
  };
  auto pos = [&](double s) {
    const double env = smoothstep((s - 5.0) / 3.0) * smoothstep((T - 5.0 - s) / 3.0);
    const double a = 1.5 * o.speed_scale * env;
    return Eigen::Vector3d(a * std::sin(2 * M_PI * 0.21 * s), a * std::sin(2 * M_PI * 0.29 * s + 0.5), zprof(s));
  };
  // Derivatives by central differences of the analytic position: accurate enough for a reference.
  const double h = 1e-3;
  Reference r;
  r.p = pos(t);
  r.v = (pos(t + h) - pos(t - h)) / (2 * h);
  r.a = (pos(t + h) - 2 * pos(t) + pos(t - h)) / (h * h);
  return r;
}

// Flies the truth model; the controller uses nominal (mass, inertia, allocation).
inline FlightLog synthetic_flight(const model::VehicleModel& truth, const SyntheticOptions& o) {
  model::VehicleModel nominal = truth;
  nominal.effects = {};
  model::RigidBodyPlant plant(truth);
  const model::Mixer mixer(nominal);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> hold(0.05, 0.25), level(-1.0, 1.0);
  const double dt = 1.0 / o.step_hz, g = nominal.gravity_mps2, m = nominal.mass_kg;
  const Eigen::Vector3d j = nominal.inertia_kgm2;
  Eigen::Vector3d integral = Eigen::Vector3d::Zero(), dither = Eigen::Vector3d::Zero();
  double dither_until = 0.0;
  FlightLog log;
  const size_t steps = static_cast<size_t>(o.duration_s * o.step_hz);
  for (size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto& s = plant.state();
    const Reference ref = reference(t, o);
    // Position loop with integral action on all axes (it absorbs a thrust or mass error).
    const Eigen::Vector3d e = ref.p - s.position_m;
    integral += e * dt;
    const Eigen::Vector3d acc = ref.a + 6.0 * e + 4.0 * (ref.v - s.velocity_mps) + 2.0 * integral;
    Eigen::Vector3d f = m * (acc + Eigen::Vector3d(0, 0, g));
    f.z() = std::max(f.z(), 0.2 * m * g);
    const Eigen::Matrix3d r = s.attitude.toRotationMatrix();
    const double thrust = f.dot(r.col(2));
    // Desired attitude: body z along f, yaw zero.
    const Eigen::Vector3d zb = f.normalized();
    const Eigen::Vector3d yb = zb.cross(Eigen::Vector3d::UnitX()).normalized();
    const Eigen::Vector3d xb = yb.cross(zb);
    Eigen::Matrix3d rd;
    rd << xb, yb, zb;
    const Eigen::Matrix3d er_m = rd.transpose() * r - r.transpose() * rd;
    const Eigen::Vector3d er(0.5 * er_m(2, 1), 0.5 * er_m(0, 2), 0.5 * er_m(1, 0));
    if (t >= dither_until) {
      dither = 0.015 * Eigen::Vector3d(level(rng), level(rng), 0.5 * level(rng));
      dither_until = t + hold(rng);
    }
    const Eigen::Vector3d w = s.omega_radps;
    const Eigen::Vector3d tau = -j.cwiseProduct(120.0 * er + 18.0 * w) + w.cross(j.cwiseProduct(w)) + dither;
    std::array<double, model::kMaxRotors> cmd{};
    mixer.mix(Eigen::Vector4d(thrust, tau.x(), tau.y(), tau.z()), cmd.data());
    // Record the state at t and the command that will be held until t + dt.
    log.t.push_back(t);
    log.position.push_back(s.position_m + o.position_noise * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    log.velocity.push_back(s.velocity_mps + o.velocity_noise * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    log.attitude.push_back(s.attitude);
    log.omega.push_back(w + o.omega_noise * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)));
    log.command.push_back(cmd);
    if (o.record_speeds) {
      Rotors sp{};
      for (int i = 0; i < nominal.rotor_count; ++i) sp[static_cast<size_t>(i)] = s.rotor_radps[static_cast<size_t>(i)] + o.speed_noise * n01(rng);
      log.speed.push_back(sp);
    }
    log.airborne.push_back(plant.landed() ? 0 : 1);
    if (o.record_imu) {
      const Eigen::Vector3d na(n01(rng), n01(rng), n01(rng)), ng(n01(rng), n01(rng), n01(rng));
      log.accel.push_back(plant.specific_force() + o.accel_bias + o.accel_noise * na);
      log.gyro.push_back(s.omega_radps + o.gyro_bias + o.gyro_noise * ng);
    }
    for (int i = 0; i < o.substeps; ++i) plant.step(dt / o.substeps, cmd);
  }
  return log;
}

}  // namespace flight::modelfit::test
