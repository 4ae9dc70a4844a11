#include "replay.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "flight/model/effects.hpp"

namespace flight::modelfit {

namespace fm = flight::model;

std::string make_replay(const FlightLog& log, const fm::VehicleModel& nominal, Replay& r) {
  if (auto e = log.check(); !e.empty()) return e;
  r = Replay{};
  r.log = &log;
  r.nominal = nominal;
  r.n = log.size() - 1;
  const int rotors = nominal.rotor_count;
  r.channels = kWrenchChannels + (log.has_speed() ? rotors : 0);
  r.names = {"force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z"};
  if (log.has_speed())
    for (int i = 0; i < rotors; ++i) r.names.push_back("motor_" + std::to_string(i + 1));
  r.dt.resize(r.n);
  r.t_mid.resize(r.n);
  r.z_mid.resize(r.n);
  r.v_body.resize(r.n);
  r.q_mid.resize(r.n);
  r.omega_mid.resize(r.n);
  r.wrench_measured.resize(r.n);
  r.valid.resize(r.n);
  const Eigen::Vector3d j = nominal.inertia_kgm2;
  const Eigen::Vector3d g_up(0, 0, nominal.gravity_mps2);
  const bool accel = log.accel.size() == log.size(), gyro = log.gyro.size() == log.size();
  if (accel) r.sources.force = "accelerometer";
  if (gyro) r.sources.torque = "gyro";
  // Per interval: specific force and body rates as the state's differences imply them, and as
  // the IMU read them; the biases are what separates the two on average.
  std::vector<Eigen::Vector3d> f_state(r.n), w_state(r.n), f_imu(accel ? r.n : 0), w_imu(gyro ? r.n : 0), w_att(gyro ? r.n : 0);
  std::vector<uint8_t> in_air(r.n);
  size_t uniform = 0;  // intervals within a flight (not the gap before another)
  for (size_t k = 0; k < r.n; ++k) {
    const double h = log.t[k + 1] - log.t[k];
    r.dt[k] = h;
    r.t_mid[k] = 0.5 * (log.t[k] + log.t[k + 1]);
    r.z_mid[k] = 0.5 * (log.position[k].z() + log.position[k + 1].z());
    const Eigen::Quaterniond q = log.attitude[k].normalized().slerp(0.5, log.attitude[k + 1].normalized());
    const Eigen::Vector3d v = 0.5 * (log.velocity[k] + log.velocity[k + 1]);
    r.v_body[k] = q.conjugate() * v;
    r.q_mid[k] = q;
    f_state[k] = q.conjugate() * ((log.velocity[k + 1] - log.velocity[k]) / h + g_up);
    w_state[k] = 0.5 * (log.omega[k] + log.omega[k + 1]);
    if (accel) f_imu[k] = 0.5 * (log.accel[k] + log.accel[k + 1]);
    if (gyro) {
      w_imu[k] = 0.5 * (log.gyro[k] + log.gyro[k + 1]);
      w_att[k] = rates_between(log.attitude[k], log.attitude[k + 1], h);
    }
    in_air[k] = log.airborne[k] && log.airborne[k + 1] && r.z_mid[k] > kContactHeight_m && !log.starts_flight(k + 1);
    if (!log.starts_flight(k + 1)) {
      r.mean_dt += h;
      ++uniform;
    }
  }
  auto minus = [](const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
    std::vector<Eigen::Vector3d> d(a.size());
    for (size_t k = 0; k < a.size(); ++k) d[k] = a[k] - b[k];
    return d;
  };
  // In the air only: on the ground the contact's forces act and a landing's impact is not in the
  // velocity the accelerometer saw.
  if (accel) r.sources.accel_bias = mean_offset(minus(f_imu, f_state), r.dt, in_air);
  if (gyro) r.sources.gyro_bias = mean_offset(minus(w_imu, w_att), r.dt, in_air);
  for (size_t k = 0; k < r.n; ++k) {
    const double h = r.dt[k];
    const Eigen::Vector3d f = nominal.mass_kg * (accel ? Eigen::Vector3d(f_imu[k] - r.sources.accel_bias.value) : f_state[k]);
    const Eigen::Vector3d w = gyro ? Eigen::Vector3d(w_imu[k] - r.sources.gyro_bias.value) : w_state[k];
    const Eigen::Vector3d dw = gyro ? Eigen::Vector3d((log.gyro[k + 1] - log.gyro[k]) / h)
                                    : Eigen::Vector3d((log.omega[k + 1] - log.omega[k]) / h);
    r.omega_mid[k] = w;
    const Eigen::Vector3d tau = j.cwiseProduct(dw) + w.cross(j.cwiseProduct(w));
    r.wrench_measured[k] << f, tau;
    r.valid[k] = in_air[k] && f.allFinite() && tau.allFinite();
  }
  r.noise_lag.assign(static_cast<size_t>(r.channels), 1);
  for (int c = 0; c < kForceChannels && accel; ++c) r.noise_lag[static_cast<size_t>(c)] = 2;
  for (int c = kForceChannels; c < kWrenchChannels && gyro; ++c) r.noise_lag[static_cast<size_t>(c)] = 2;
  r.mean_dt /= static_cast<double>(std::max<size_t>(1, uniform));
  r.measured_all.resize(static_cast<size_t>(r.channels) * r.n);
  for (int c = 0; c < r.channels; ++c)
    for (size_t k = 0; k < r.n; ++k) r.measured_all[static_cast<size_t>(c) * r.n + k] = r.measured(c, k);
  simulate_rotors(log, nominal, fm::ModelEffects{}, r.sim_nominal);
  return {};
}

double Replay::measured(int c, size_t k) const {
  if (c < kWrenchChannels) return wrench_measured[k][c];
  return log->speed[k + 1][static_cast<size_t>(c - kWrenchChannels)];
}

bool changes_rotor_speeds(const fm::ModelEffects& e) {
  return e.motor_lag.enabled || e.transport_delay.enabled || e.battery_sag.enabled || e.weak_motor.enabled;
}

void simulate_rotors(const FlightLog& log, const fm::VehicleModel& m, const fm::ModelEffects& e,
                     std::vector<Rotors>& out) {
  const size_t n = log.size();
  out.resize(n);
  const int rotors = m.rotor_count;
  long first = 0;  // the current flight's first sample: a delayed command never reaches before it
  auto held = [&](long j, int i) {
    const size_t at = static_cast<size_t>(std::clamp<long>(j, first, static_cast<long>(n) - 1));
    return std::clamp(log.command[at][static_cast<size_t>(i)], m.rotor_speed_min_radps, m.rotor_speed_max_radps);
  };
  // The first sample starts from the recorded speed when there is one, else from the command.
  for (int i = 0; i < rotors; ++i)
    out[0][static_cast<size_t>(i)] = log.has_speed() ? log.speed[0][static_cast<size_t>(i)] : held(0, i);
  const double delay = fm::command_delay(e);
  double charge_ah = 0.0;  // battery_sag: drawn since the recording began, as in the plant
  // exp(-span / tau) takes a few distinct values (two spans of a uniform sampling, one or two time
  // constants): remembering the last few saves most of the exponentials, the bulk of this loop.
  struct Decay {
    double span = -1.0, tau = -1.0, value = 0.0;
  };
  std::array<Decay, 4> memo{};
  size_t memo_next = 0;
  auto decay = [&](double span, double tau) {
    for (const auto& d : memo)
      if (d.span == span && d.tau == tau) return d.value;
    memo[memo_next] = {span, tau, std::exp(-span / tau)};
    const double v = memo[memo_next].value;
    memo_next = (memo_next + 1) % memo.size();
    return v;
  };
  for (size_t k = 0; k + 1 < n; ++k) {
    if (log.starts_flight(k + 1)) {
      // Another flight: its motors and battery start from its own first sample.
      for (int i = 0; i < rotors; ++i)
        out[k + 1][static_cast<size_t>(i)] = log.has_speed() ? log.speed[k + 1][static_cast<size_t>(i)] : held(static_cast<long>(k) + 1, i);
      charge_ah = 0.0;
      first = static_cast<long>(k) + 1;
      continue;
    }
    const double h = log.t[k + 1] - log.t[k];
    // The delayed command over [t_k, t_k+1): the command of sample k - s - 1 for the first r seconds,
    // then that of k - s, where delay = s h + r (held commands, nearly uniform sampling).
    const double steps = delay / h;
    const long s = static_cast<long>(std::floor(steps));
    const double r = (steps - static_cast<double>(s)) * h;
    const long kk = static_cast<long>(k);
    for (int i = 0; i < rotors; ++i) {
      double w = out[k][static_cast<size_t>(i)];
      const double gain = fm::command_gain(e, i, charge_ah);
      auto relax = [&](double c, double span) {
        if (span <= 0.0) return;
        const double tau = fm::rotor_time_constant(e, m.motor_time_constant_s, c, w);
        w = c + (w - c) * decay(span, tau);
      };
      relax(gain * held(kk - s - 1, i), r);
      relax(gain * held(kk - s, i), h - r);
      out[k + 1][static_cast<size_t>(i)] = w;
    }
    charge_ah += 0.5 * h *
                 (fm::battery_current_ah_per_s(e, m.k_drag, out[k].data(), rotors) +
                  fm::battery_current_ah_per_s(e, m.k_drag, out[k + 1].data(), rotors));
  }
}

void predict(const Replay& r, const fm::ModelEffects& e, std::vector<double>& out) {
  const FlightLog& log = *r.log;
  const fm::VehicleModel& m = r.nominal;
  const int rotors = m.rotor_count;
  out.assign(static_cast<size_t>(r.channels) * r.n, 0.0);
  std::vector<Rotors> own;
  if (changes_rotor_speeds(e)) simulate_rotors(log, m, e, own);
  const std::vector<Rotors>& sim = changes_rotor_speeds(e) ? own : r.sim_nominal;
  const std::vector<Rotors>& drive = log.has_speed() ? log.speed : sim;
  const auto alloc = m.allocation();
  const double mass_true = fm::true_mass(e, m.mass_kg);
  const double mass_ratio = m.mass_kg / mass_true;
  const Eigen::Vector3d wind = fm::mean_wind(e);
  // W = sum(s_i w_i) of rotor_gyro, from the simulated speeds: differences of measured speeds
  // would be mostly noise, which biases a fit towards no effect.
  std::vector<double> w_sum;
  if (e.rotor_gyro.enabled) {
    w_sum.resize(log.size());
    for (size_t k = 0; k < log.size(); ++k) {
      w_sum[k] = 0.0;
      for (int i = 0; i < rotors; ++i) w_sum[k] += (alloc(3, i) >= 0.0 ? 1.0 : -1.0) * sim[k][static_cast<size_t>(i)];
    }
  }
  Eigen::VectorXd sq(rotors);
  for (size_t k = 0; k < r.n; ++k) {
    for (int i = 0; i < rotors; ++i) {
      const double a = drive[k][static_cast<size_t>(i)], b = drive[k + 1][static_cast<size_t>(i)];
      sq[i] = 0.5 * (a * a + b * b);  // mean of w^2 over the interval (trapezoid)
    }
    const Eigen::Vector4d u = alloc * sq;
    const double f = fm::rotor_force_factor(e, r.z_mid[k]);
    // m_nom (a + g) = (m_nom / m_true) f T e_z + m_nom a_drag: the measured side uses the nominal mass.
    const Eigen::Vector3d air_body =
        wind.isZero() ? r.v_body[k] : Eigen::Vector3d(r.v_body[k] - r.q_mid[k].conjugate() * wind);
    const Eigen::Vector3d force = Eigen::Vector3d(0, 0, mass_ratio * f * u[0]) +
                                  m.mass_kg * fm::drag_accel_body(e, air_body, mass_true);
    for (int c = 0; c < 3; ++c) out[static_cast<size_t>(c) * r.n + k] = force[c];
    Eigen::Vector3d torque(f * u[1], f * u[2], u[3]);
    torque += fm::cog_offset_torque(e, f * u[0]);
    if (e.rotor_gyro.enabled)
      torque += fm::rotor_gyro_torque(e, r.omega_mid[k], 0.5 * (w_sum[k] + w_sum[k + 1]),
                                      (w_sum[k + 1] - w_sum[k]) / r.dt[k]);
    for (int c = 0; c < 3; ++c) out[static_cast<size_t>(3 + c) * r.n + k] = torque[c];
    for (int c = kWrenchChannels; c < r.channels; ++c)
      out[static_cast<size_t>(c) * r.n + k] = sim[k + 1][static_cast<size_t>(c - kWrenchChannels)];
  }
}

void residual(const Replay& r, const fm::ModelEffects& e, std::vector<double>& out) {
  predict(r, e, out);
  for (int c = 0; c < r.channels; ++c)
    for (size_t k = 0; k < r.n; ++k) {
      double& v = out[static_cast<size_t>(c) * r.n + k];
      v = r.measured_all[static_cast<size_t>(c) * r.n + k] - v;
    }
}

}  // namespace flight::modelfit
