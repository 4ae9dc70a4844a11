// lpf_pid: seed 002's LPF-PID (Mohammed, Mary) on a multirotor.
//
//   each of roll, pitch, yaw and altitude: K(s) = Kp + Ki/s + Kd s/(N s + 1)      (eq. 19)
//                                          on r - F y, F(s) = 1/(Tf s + 1)         (eq. 20)
//   discretised by Tustin at the loop period in create() (lib/control/lpf_pid.hpp)
//   horizontal: the position -> speed -> tilt cascade of seed 000 eq. 15 (lib/control/position_cascade.hpp)
//
// Interpretation. The paper controls the decoupled pitch and yaw of a 2-DOF helicopter in motor
// volts, with gains tuned by fixed-structure H-infinity on its models (17)-(18). On a multirotor
// each attitude axis is decoupled by the mixer instead (torques about body axes), and the plant
// of each axis is J s^2 up to the motor lag: the controller outputs angular acceleration, times J
// gives the torque (plus the gyroscopic w x J w, so that the axes stay decoupled when spinning).
// Altitude likewise outputs vertical acceleration, thrust = m (g + a) / (cos(roll) cos(pitch)).
// The default gains place each axis as a damped second-order loop (roll/pitch about 10 rad/s,
// yaw 4 rad/s, altitude 3 rad/s) with slow integral action; N and Tf are chosen so that the
// filters cost under 10 degrees of phase at crossover, which the paper's H-infinity design
// trades against noise: it is the same structure, not the same numbers.
//
// The attitude derivative is taken from the filtered angle, as the paper's structure has it,
// not from the gyro; with derivative_weight 0 the tilt references the speed loop sends do not
// kick the derivative.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "flight/control/attitude.hpp"
#include "flight/control/lpf_pid.hpp"
#include "flight/control/position_cascade.hpp"
#include "flight/lpf_pid_params.hpp"
#include "flight/plugin.hpp"

namespace flight::plugins::lpf_pid {

using control::LpfPid;
using control::LpfPidGains;
using plugin::param;

namespace {

control::PidGains pid_from(const YAML::Node& n, const char* section, control::PidGains g) {
  g.kp = param(n, "kp", g.kp);
  g.ti_s = param(n, "ti_s", g.ti_s);
  g.td_s = param(n, "td_s", g.td_s);
  if (!std::isfinite(g.kp) || g.kp < 0.0 || !(g.ti_s > 0.0) || !std::isfinite(g.td_s) || g.td_s < 0.0)
    throw std::invalid_argument(std::string(section) + ": gains must be kp >= 0, ti_s > 0 (or .inf), td_s >= 0");
  return g;
}

double positive(const YAML::Node& p, const char* key, double fallback) {
  const double v = param(p, key, fallback);
  if (!std::isfinite(v) || v <= 0.0) throw std::invalid_argument(std::string("'") + key + "' must be positive");
  return v;
}

YAML::Node child(const YAML::Node& p, const char* key) { return p ? p[key] : YAML::Node(); }

// Euler-angle rates from body rates (ZYX): what the angle measurements move at.
Eigen::Vector3d euler_rates(const control::Euler& e, const Eigen::Vector3d& w) {
  const double sr = std::sin(e.roll), cr = std::cos(e.roll);
  const double cp = std::max(std::cos(e.pitch), 1e-3), tp = std::sin(e.pitch) / cp;
  return {w.x() + sr * tp * w.y() + cr * tp * w.z(), cr * w.y() - sr * w.z(), (sr * w.y() + cr * w.z()) / cp};
}

}  // namespace

class LpfPidController final : public plugin::Controller {
 public:
  explicit LpfPidController(const plugin::Design& d) : v_(d.vehicle) {
    const YAML::Node& p = d.params;
    if (!(v_.mass_kg > 0.0) || !(v_.gravity_mps2 > 0.0) || !(v_.k_thrust > 0.0) || v_.rotor_count < 1)
      throw std::invalid_argument("vehicle model: mass, gravity, k_thrust and rotor_count must be positive");
    j_ = Eigen::Vector3d(v_.inertia_kgm2[0], v_.inertia_kgm2[1], v_.inertia_kgm2[2]);
    if (!(j_.minCoeff() > 0.0)) throw std::invalid_argument("vehicle model: inertia must be positive");

    control::PositionCascadeGains cg;
    cg.max_tilt_rad = positive(p, "max_tilt_rad", cg.max_tilt_rad);
    cg.max_speed_mps = positive(p, "max_speed_mps", cg.max_speed_mps);
    cg.accel_filter_s = positive(p, "speed_derivative_filter_s", cg.accel_filter_s);
    cg.acceleration_feedforward = param(p, "acceleration_feedforward", true);
    const std::string ht = param<std::string>(p, "handover_torque", "blend");
    if (ht != "blend" && ht != "integral") throw std::invalid_argument("handover_torque must be blend or integral");
    torque_into_integrals_ = ht == "integral";
    cg.gravity_mps2 = v_.gravity_mps2;
    cg.position = pid_from(child(p, "position"), "position", cg.position);
    cg.speed = pid_from(child(p, "speed"), "speed", cg.speed);
    loops_.cascade = control::PositionCascade(cg);

    const double period = d.period_s;
    LpfPidGains att{100.0, 50.0, 17.0, 0.006, 0.003, 0.0, 30.0, 150.0};
    att = plugin::lpf_pid_gains(child(p, "attitude"), "attitude", att);
    loops_.roll = loops_.pitch = LpfPid(att, period);
    LpfPidGains yaw{16.0, 4.0, 7.0, 0.01, 0.003, 0.0, 10.0, 30.0};
    loops_.yaw = LpfPid(plugin::lpf_pid_gains(child(p, "yaw"), "yaw", yaw), period);
    LpfPidGains alt{9.0, 3.0, 5.4, 0.02, 0.01, 1.0, 3.0, 0.8 * v_.gravity_mps2};
    loops_.alt = LpfPid(plugin::lpf_pid_gains(child(p, "altitude"), "altitude", alt), period);

    max_tilt_comp_ = 1.0 / std::cos(std::min(1.2, 1.5 * cg.max_tilt_rad));
    max_thrust_ = 0.95 * v_.rotor_count * v_.k_thrust * v_.rotor_speed_max_radps * v_.rotor_speed_max_radps;
  }

  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    if ((in.flags & FLIGHT_INPUT_ON_GROUND) != 0) reset();
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    const Eigen::Vector3d pos = plugin::vec3(in.position_m), vel = plugin::vec3(in.velocity_mps);
    const control::TiltReference tilt =
        loops_.cascade.update(pos, vel, plugin::vec3(in.ref_position_m), plugin::vec3(in.ref_velocity_mps),
                              plugin::vec3(in.ref_acceleration_mps2), e.yaw, in.dt_s);

    // Yaw runs on an unwrapped angle so that the filters never see the jump at +-pi; the
    // reference is brought next to it the short way round.
    if (!loops_.have_yaw) {
      loops_.yaw_unwrapped = e.yaw;
      loops_.have_yaw = true;
    } else {
      loops_.yaw_unwrapped += control::wrap_pi(e.yaw - loops_.yaw_last);
    }
    loops_.yaw_last = e.yaw;
    const double yaw_ref = loops_.yaw_unwrapped + control::wrap_pi(in.ref_yaw_rad - loops_.yaw_unwrapped);

    // The derivative acts on the measurement only (no kick on reference steps), so the tilt rate
    // that the reference's acceleration asks for is fed forward through the same gain.
    alpha_ = Eigen::Vector3d(loops_.roll.update(tilt.roll, e.roll) + loops_.roll.gains().kd * tilt.roll_rate,
                             loops_.pitch.update(tilt.pitch, e.pitch) + loops_.pitch.gains().kd * tilt.pitch_rate,
                             loops_.yaw.update(yaw_ref, loops_.yaw_unwrapped));
    const Eigen::Vector3d w = plugin::vec3(in.angular_velocity_radps);
    const Eigen::Vector3d torque = j_.cwiseProduct(alpha_) + w.cross(j_.cwiseProduct(w));

    tilt_comp_ = std::min(1.0 / std::max(std::cos(e.roll) * std::cos(e.pitch), 1e-3), max_tilt_comp_);
    const double az = loops_.alt.update(in.ref_position_m[2], in.position_m[2]) + in.ref_acceleration_mps2[2];
    const double thrust_raw = v_.mass_kg * tilt_comp_ * (v_.gravity_mps2 + az);
    const double thrust = std::clamp(thrust_raw, 0.0, max_thrust_);
    thrust_unclamped_ = thrust_raw;

    out.count = 4;
    out.values[0] = thrust;
    out.values[1] = torque.x();
    out.values[2] = torque.y();
    out.values[3] = torque.z();
    for (uint32_t i = 0; i < out.count; ++i)
      if (!std::isfinite(out.values[i])) return FLIGHT_PLUGIN_ERROR;
    return thrust == thrust_raw ? FLIGHT_PLUGIN_OK : FLIGHT_PLUGIN_SATURATED;
  }

  // Bumpless: every filter starts in the steady state of the measured motion (angles moving at
  // the measured rates), the speed loop asks for the tilt the vehicle has, and the altitude
  // integral takes whatever makes the next thrust the applied one (a trim: it persists). The
  // torques differ by a transient of the two controllers' loops; stored in the attitude
  // integrals it would stay for about kp/ki = 2 s and, on a circle, push the vehicle 4-5 cm off,
  // so by default (handover_torque: blend) those integrals start empty and flightd fades the
  // difference out over swap.blend_s (0.4-1.4 cm). handover_torque: integral makes every axis
  // exact. The outer loops make the references depend on the whole state, so the integrals are
  // found from a trial step: the output is linear in each integral, and the trial's state is
  // thrown away.
  int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept override {
    reset();
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    const Eigen::Vector3d w = plugin::vec3(in.angular_velocity_radps);
    const Eigen::Vector3d de = euler_rates(e, w);
    loops_.cascade.preset({e.roll, e.pitch}, plugin::vec3(in.velocity_mps), plugin::vec3(in.ref_acceleration_mps2),
                          e.yaw);
    loops_.roll.preset(0.0, e.roll, e.roll, de.x());
    loops_.pitch.preset(0.0, e.pitch, e.pitch, de.y());
    // The next step() sees yaw_last == yaw and so feeds the yaw filter exactly e.yaw.
    loops_.have_yaw = true;
    loops_.yaw_last = e.yaw;
    loops_.yaw_unwrapped = e.yaw;
    loops_.yaw.preset(0.0, e.yaw, e.yaw, de.z());
    loops_.alt.preset(0.0, in.ref_position_m[2], in.position_m[2], in.velocity_mps[2]);
    if (applied.count < 4) return FLIGHT_PLUGIN_OK;

    const Loops saved = loops_;
    flight_plugin_output trial{};
    trial.struct_size = sizeof(trial);
    if (step(in, trial) == FLIGHT_PLUGIN_ERROR) {
      loops_ = saved;
      return FLIGHT_PLUGIN_ERROR;
    }
    const Eigen::Vector3d trial_alpha = alpha_;
    const double trial_thrust = thrust_unclamped_, comp = tilt_comp_;
    loops_ = saved;

    const Eigen::Vector3d tau(applied.values[1], applied.values[2], applied.values[3]);
    const Eigen::Vector3d want_alpha = (tau - w.cross(j_.cwiseProduct(w))).cwiseQuotient(j_);
    if (torque_into_integrals_) {
      loops_.roll.shift_integral(want_alpha.x() - trial_alpha.x());
      loops_.pitch.shift_integral(want_alpha.y() - trial_alpha.y());
      loops_.yaw.shift_integral(want_alpha.z() - trial_alpha.z());
    }
    loops_.alt.shift_integral((applied.values[0] - trial_thrust) / (v_.mass_kg * comp));
    return FLIGHT_PLUGIN_OK;
  }

  void reset() noexcept override {
    loops_.cascade.reset();
    loops_.roll.reset();
    loops_.pitch.reset();
    loops_.yaw.reset();
    loops_.alt.reset();
    loops_.have_yaw = false;
  }

 private:
  // Everything step() changes, so that handover can run a trial step and take it back.
  struct Loops {
    control::PositionCascade cascade;
    LpfPid roll, pitch, yaw, alt;
    double yaw_unwrapped = 0.0, yaw_last = 0.0;
    bool have_yaw = false;
  };

  flight_vehicle v_;
  Eigen::Vector3d j_;
  Loops loops_;
  double max_tilt_comp_ = 2.0, max_thrust_ = 0.0;
  // What the last step() computed before the conversion to thrust and torque.
  Eigen::Vector3d alpha_ = Eigen::Vector3d::Zero();
  double tilt_comp_ = 1.0, thrust_unclamped_ = 0.0;
  bool torque_into_integrals_ = false;
};

}  // namespace flight::plugins::lpf_pid

FLIGHT_PLUGIN_EXPORT(flight::plugins::lpf_pid::LpfPidController, "lpf_pid", "1.0.0",
                     "Seed 002: PID with filtered derivative and a low-pass filtered measurement (eq. 19-20), "
                     "Tustin, on attitude and altitude; position/speed cascade (seed 000 eq. 15)",
                     FLIGHT_OUTPUT_THRUST_TORQUE);
