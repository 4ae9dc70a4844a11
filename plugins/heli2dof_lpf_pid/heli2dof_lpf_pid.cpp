// heli2dof_lpf_pid: seed 002's controller (Mohammed, Mary) for its 2-DOF helicopter, as a plugin.
//
//   plant: (Jp + m l^2) pitch'' = Kp1 Vp + Kp2 Vy - Bp pitch' + zeta                    (eq. 1-4)
//          linearised at pitch 0 into x' = A x + B u, y = [pitch, yaw]                  (eq. 9-11)
//   decoupling: Vp = v_p + G_p v_y, Vy = G_y v_p + v_y, G_p = -b32/b31, G_y = -b41/b42   (eq. 12-16)
//   each axis:  v = K(s) (r - F(s) y), K = Kp + Ki/s + Kd s/(N s + 1), F = 1/(Tf s + 1) (eq. 19-20)
//   plus the trim voltages that hold pitch 0 against gravity, fed forward
//
// The design runs in create() from the vehicle model flightd hands over (ABI 1.1's heli_* fields
// of flight_vehicle: Table I of the paper in deploy/models/heli2dof.yaml) and the gains of
// params.yaml; lib/control/heli2dof_lpf_pid.hpp holds the law, discretised by Tustin at the loop
// period. The default gains are ours, not the paper's (its gains are for its models (17)-(18), not
// Table I's; see docs/papers.md): each decoupled loop g/(s(s - a)) placed at (s + a)(s^2 + 2 0.8 w s + w^2)
// with w = 8 rad/s for pitch and 4 rad/s for yaw, the same as the in-process test
// (tests/unit/heli2dof_closed_loop_test.cpp).
//
// Measurements. Pitch (nose up) and yaw come from the attitude quaternion, which flight-sim,
// flight-mocap and flight-estimator carry as yaw about world z followed by the pitch, a negative
// rotation about body (FLU) y; yaw is unwrapped so that the filters never see the jump at +-pi.
// References: ref_pitch_rad (ABI 1.1; 0 from a 1.0 host) and ref_yaw_rad.
//
// Output: FLIGHT_OUTPUT_MOTOR_VOLTAGE [Vp, Vy], clipped to the model's amplifier limits (and
// FLIGHT_PLUGIN_SATURATED then). Handover is exact: the filters start in the steady state of the
// measured motion and the integrals take whatever makes the next output the applied voltages.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "flight/control/attitude.hpp"
#include "flight/control/heli2dof_lpf_pid.hpp"
#include "flight/control/lpf_pid.hpp"
#include "flight/model/heli2dof.hpp"
#include "flight/lpf_pid_params.hpp"
#include "flight/plugin.hpp"

namespace flight::plugins::heli2dof_lpf_pid {

using control::LpfPidGains;
using plugin::param;

namespace {

YAML::Node child(const YAML::Node& p, const char* key) { return p ? p[key] : YAML::Node(); }

model::Heli2DofModel model_from(const flight_vehicle& v) {
  if (!FLIGHT_VEHICLE_HAS(&v, heli_pitch_limits_rad) || v.vehicle_kind != FLIGHT_VEHICLE_HELI2DOF)
    throw std::invalid_argument("this controller flies the 2-DOF helicopter (a model file of kind heli2dof, ABI 1.1)");
  model::Heli2DofModel m;
  m.kp1_nm_per_v = v.heli_kp1_nm_per_v;
  m.kp2_nm_per_v = v.heli_kp2_nm_per_v;
  m.ky1_nm_per_v = v.heli_ky1_nm_per_v;
  m.ky2_nm_per_v = v.heli_ky2_nm_per_v;
  m.bp_nms = v.heli_bp_nms;
  m.by_nms = v.heli_by_nms;
  m.jp_kgm2 = v.heli_jp_kgm2;
  m.jy_kgm2 = v.heli_jy_kgm2;
  m.mass_kg = v.mass_kg;
  m.arm_m = v.heli_arm_m;
  m.gravity_mps2 = v.gravity_mps2;
  m.voltage_max_v = {v.heli_voltage_max_v[0], v.heli_voltage_max_v[1]};
  m.pitch_limits_rad = {v.heli_pitch_limits_rad[0], v.heli_pitch_limits_rad[1]};
  if (auto bad = model::validate(m); !bad.empty()) throw std::invalid_argument("vehicle model: " + bad);
  return m;
}

// Pitch (nose up) and yaw of the helicopter's attitude: yaw about z, then -pitch about body y.
struct Angles {
  double pitch, yaw;
};
Angles angles(const flight_plugin_input& in) {
  const control::Euler e = control::euler_zyx(plugin::attitude(in));
  return {-e.pitch, e.yaw};
}

}  // namespace

class Heli2DofLpfPidController final : public plugin::Controller {
 public:
  explicit Heli2DofLpfPidController(const plugin::Design& d) : m_(model_from(d.vehicle)) {
    const YAML::Node& p = d.params;
    // Defaults: the in-process test's gains (tests/unit/heli2dof_closed_loop_test.cpp).
    const LpfPidGains pitch = plugin::lpf_pid_gains(child(p, "pitch"), "pitch", {49.0, 45.0, 3.19, 0.01, 0.005, 0.0, 10.0, 24.0});
    const LpfPidGains yaw = plugin::lpf_pid_gains(child(p, "yaw"), "yaw", {36.7, 18.0, 6.25, 0.01, 0.005, 0.0, 10.0, 24.0});
    const bool trim_ff = param(p, "trim_feedforward", true);
    const model::Heli2DofLinear l = model::linearise_heli2dof(m_);  // eq. 9-10
    const Eigen::Matrix2d b_rates = l.B.bottomRows<2>();
    c_ = control::Heli2DofLpfPid(pitch, yaw, control::static_decoupler(b_rates),  // eq. 15-16
                                 trim_ff ? Eigen::Vector2d(l.trim_v) : Eigen::Vector2d::Zero(), d.period_s);
  }

  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    const Angles a = angles(in);
    if (!have_yaw_) {
      yaw_unwrapped_ = a.yaw;
      have_yaw_ = true;
    } else {
      yaw_unwrapped_ += control::wrap_pi(a.yaw - yaw_last_);
    }
    yaw_last_ = a.yaw;
    const double yaw_ref = yaw_unwrapped_ + control::wrap_pi(in.ref_yaw_rad - yaw_unwrapped_);
    const double pitch_ref = FLIGHT_INPUT_HAS(&in, ref_pitch_rad) ? in.ref_pitch_rad : 0.0;
    const Eigen::Vector2d u = c_.update(pitch_ref, yaw_ref, a.pitch, yaw_unwrapped_);
    out.count = 2;
    bool clipped = false;
    for (int i = 0; i < 2; ++i) {
      const double lim = m_.voltage_max_v[static_cast<size_t>(i)];
      out.values[i] = std::clamp(u[i], -lim, lim);
      clipped = clipped || out.values[i] != u[i];
      if (!std::isfinite(out.values[i])) return FLIGHT_PLUGIN_ERROR;
    }
    return clipped ? FLIGHT_PLUGIN_SATURATED : FLIGHT_PLUGIN_OK;
  }

  int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept override {
    reset();
    const Angles a = angles(in);
    // The next step() sees yaw_last == yaw and so feeds the yaw loop exactly this yaw.
    have_yaw_ = true;
    yaw_last_ = yaw_unwrapped_ = a.yaw;
    const double yaw_ref = a.yaw + control::wrap_pi(in.ref_yaw_rad - a.yaw);
    const double pitch_ref = FLIGHT_INPUT_HAS(&in, ref_pitch_rad) ? in.ref_pitch_rad : 0.0;
    // Body rates (FLU) of yaw-then-pitch: q = -pitch', r = cos(pitch) yaw'.
    const double pitch_rate = -in.angular_velocity_radps[1];
    const double yaw_rate = in.angular_velocity_radps[2] / std::max(std::cos(a.pitch), 1e-3);
    if (applied.count < 2 || !std::isfinite(applied.values[0]) || !std::isfinite(applied.values[1])) return FLIGHT_PLUGIN_OK;
    c_.preset(Eigen::Vector2d(applied.values[0], applied.values[1]), pitch_ref, yaw_ref, a.pitch, a.yaw, pitch_rate, yaw_rate);
    return FLIGHT_PLUGIN_OK;
  }

  void reset() noexcept override {
    c_.reset();
    have_yaw_ = false;
  }

 private:
  model::Heli2DofModel m_;
  control::Heli2DofLpfPid c_;
  double yaw_unwrapped_ = 0.0, yaw_last_ = 0.0;
  bool have_yaw_ = false;
};

}  // namespace flight::plugins::heli2dof_lpf_pid

FLIGHT_PLUGIN_EXPORT(flight::plugins::heli2dof_lpf_pid::Heli2DofLpfPidController, "heli2dof_lpf_pid", "1.0.0",
                     "Seed 002: 2-DOF helicopter, static decouplers (eq. 15-16) and an LPF-PID per axis (eq. 19-20), "
                     "trim fed forward, Tustin; motor voltages",
                     FLIGHT_OUTPUT_MOTOR_VOLTAGE);
