// pid_cascade: seed 000's four-loop cascade with its sliding-mode altitude controller.
//
//   position P(s) = Kpp (1 + 1/(Tip s) + Tdp s)  -> horizontal velocity reference     (eq. 15)
//   speed    S(s) = Kps (1 + 1/(Tis s) + Tds s)  -> roll / pitch reference (rad)      (eq. 15)
//   attitude A    = Kap                          -> body rate reference (rad/s)       (eq. 15)
//   rate     R    = Krp                          -> angular acceleration, times J     (eq. 15)
//   altitude: sliding mode, eq. 17-19 (lib/control/sliding_mode_altitude.hpp)
//   yaw: attitude P then rate P, as the other two axes.
//
// Interpretation (the paper's loops act on its identified Hummingbird transfer functions, eq.
// 11-14, in RPM units): here each loop's output is a physical quantity of the model file, so the
// same gains mean the same bandwidth on any airframe. The rate loop's angular-acceleration
// command is turned into torque with the model's inertia, and the speed loop's output is a tilt
// angle, which the physics turns into g * angle of horizontal acceleration (the role of STF(s)).
//
// Defaults are tuned for the default vehicle (seed 001's quadcopter) in lockstep simulation: no
// overshoot on a 1 m step, settling in about 2 s. The paper's own speed loop, Ziegler-Nichols
// from Kcr = 0.4, Tcr = 2.5 (Kps 0.24, Tis 1.25, Tds 0.3125), is `speed: {kcr: 0.4, tcr: 2.5}`;
// with the paper's position gains too (params/seed000_ziegler_nichols.yaml) it flies this
// airframe but overshoots a 1 m step by about 40 %: both integrators wind up during the
// transient. `speed: {identified: {...}}` does the paper's Ziegler-Nichols experiment on the model
// of the speed loop built from identified C(s) and STF(s) (eq. 11-16) instead of taking (Kcr,
// Tcr): an airframe identified the same way gets its speed gains from its own transfer functions.
// Explicit kp/ti_s/td_s override both.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "flight/control/attitude.hpp"
#include "flight/control/flat_feedforward.hpp"
#include "flight/control/identified_speed_loop.hpp"
#include "flight/control/pid.hpp"
#include "flight/control/sliding_mode_altitude.hpp"
#include "flight/control/ziegler_nichols.hpp"
#include "flight/plugin.hpp"

namespace flight::plugins::pid_cascade {

using control::Pid;
using control::PidGains;
using plugin::param;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Seed 000's design from identified transfer functions (eq. 11-16): the Ziegler-Nichols
// experiment done on the model of the speed loop (lib/control/identified_speed_loop.hpp).
control::ZnGains zn_from_identified(const YAML::Node& id, control::ZnType type) {
  control::IdentifiedSpeedLoop l;
  l.c_gain = param(id, "c_gain", l.c_gain);
  l.c_time_constant_s = param(id, "c_time_constant_s", l.c_time_constant_s);
  l.stf_gain = param(id, "stf_gain", l.stf_gain);
  l.stf_time_constant_s = param(id, "stf_time_constant_s", l.stf_time_constant_s);
  l.stf_delay_s = param(id, "stf_delay_s", l.stf_delay_s);
  l.krp = param(id, "krp", l.krp);
  l.kap = param(id, "kap", l.kap);
  return control::design_speed_pid(l, type).gains;
}

// Reads {kp, ti_s, td_s} (and optional kcr/tcr, or identified transfer functions, for
// Ziegler-Nichols) from a params sub-map.
PidGains pid_from(const YAML::Node& n, PidGains g) {
  if (n && n["identified"]) {
    if (n["kcr"]) throw std::invalid_argument("give either kcr/tcr or identified, not both");
    control::ZnType type = control::ZnType::pid;
    if (!control::parse_zn_type(param<std::string>(n, "zn_type", "pid"), type))
      throw std::invalid_argument("zn_type must be p, pi or pid");
    const auto zn = zn_from_identified(n["identified"], type);
    g.kp = zn.kp;
    g.ti_s = zn.ti_s > 0.0 ? zn.ti_s : kInf;
    g.td_s = zn.td_s;
  }
  if (n && n["kcr"]) {
    const double kcr = param(n, "kcr", 0.0), tcr = param(n, "tcr", 0.0);
    if (!(kcr > 0.0) || !(tcr > 0.0)) throw std::invalid_argument("Ziegler-Nichols needs kcr > 0 and tcr > 0");
    control::ZnType type = control::ZnType::pid;
    if (!control::parse_zn_type(param<std::string>(n, "zn_type", "pid"), type))
      throw std::invalid_argument("zn_type must be p, pi or pid");
    const auto zn = control::ziegler_nichols(kcr, tcr, type);
    g.kp = zn.kp;
    g.ti_s = zn.ti_s > 0.0 ? zn.ti_s : kInf;
    g.td_s = zn.td_s;
  }
  g.kp = param(n, "kp", g.kp);
  g.ti_s = param(n, "ti_s", g.ti_s);
  g.td_s = param(n, "td_s", g.td_s);
  if (!std::isfinite(g.kp) || g.kp < 0.0 || !(g.ti_s > 0.0) || !std::isfinite(g.td_s) || g.td_s < 0.0)
    throw std::invalid_argument("PID gains must be kp >= 0, ti_s > 0 (or .inf), td_s >= 0");
  return g;
}

double positive(const YAML::Node& p, const char* key, double fallback) {
  const double v = param(p, key, fallback);
  if (!std::isfinite(v) || v <= 0.0) throw std::invalid_argument(std::string("'") + key + "' must be positive");
  return v;
}

}  // namespace

class PidCascade final : public plugin::Controller {
 public:
  explicit PidCascade(const plugin::Design& d) : v_(d.vehicle) {
    const YAML::Node& p = d.params;
    max_tilt_ = positive(p, "max_tilt_rad", 0.35);
    max_speed_ = positive(p, "max_speed_mps", 2.0);
    max_vz_ = positive(p, "max_climb_mps", 1.5);

    PidGains pos{0.9, kInf, 0.0, kInf, max_speed_};
    pos = pid_from(p ? p["position"] : YAML::Node(), pos);
    pos.output_limit = max_speed_;
    pos.integral_limit = 0.5 * max_speed_;
    pos_x_ = pos_y_ = Pid(pos);

    PidGains spd{0.45, 3.0, 0.15, kInf, max_tilt_};
    spd = pid_from(p ? p["speed"] : YAML::Node(), spd);
    spd.output_limit = max_tilt_;
    spd.integral_limit = 0.5 * max_tilt_;
    spd_fwd_ = spd_left_ = Pid(spd);
    accel_filter_s_ = positive(p, "speed_derivative_filter_s", 0.05);
    flat_ff_ = param(p, "acceleration_feedforward", true);
    ff_ = control::FlatFeedforward(v_.gravity_mps2, max_tilt_);

    const YAML::Node att = p ? p["attitude"] : YAML::Node();
    k_att_ = positive(att, "kp", 8.0);
    k_att_yaw_ = positive(att, "kp_yaw", 3.0);
    const YAML::Node rate = p ? p["rate"] : YAML::Node();
    k_rate_ = positive(rate, "kp", 20.0);
    k_rate_yaw_ = positive(rate, "kp_yaw", 8.0);
    max_rate_ = positive(rate, "max_radps", 4.0);

    const YAML::Node alt = p ? p["altitude"] : YAML::Node();
    smc_.c1 = positive(alt, "c1", smc_.c1);
    smc_.k1 = positive(alt, "k1", smc_.k1);
    smc_.eps1 = param(alt, "eps1", smc_.eps1);
    smc_.boundary = param(alt, "boundary", smc_.boundary);
    if (!(smc_.eps1 >= 0.0) || !(smc_.boundary >= 0.0))
      throw std::invalid_argument("altitude eps1 and boundary must be >= 0");
    const double max_thrust = v_.rotor_count * v_.k_thrust * v_.rotor_speed_max_radps * v_.rotor_speed_max_radps;
    max_thrust_ = 0.95 * max_thrust;
  }

  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    const double dt = in.dt_s;
    const Eigen::Quaterniond q = plugin::attitude(in);
    const control::Euler e = control::euler_zyx(q);
    const Eigen::Vector3d pos = plugin::vec3(in.position_m), vel = plugin::vec3(in.velocity_mps);
    const Eigen::Vector3d rpos = plugin::vec3(in.ref_position_m), rvel = plugin::vec3(in.ref_velocity_mps);
    const Eigen::Vector3d racc = plugin::vec3(in.ref_acceleration_mps2);
    const bool on_ground = (in.flags & FLIGHT_INPUT_ON_GROUND) != 0;
    if (on_ground) reset();

    // Position loop (world x, y) -> velocity reference.
    const Eigen::Vector3d ep = rpos - pos;
    Eigen::Vector2d vref(pos_x_.update(ep.x(), rvel.x() - vel.x(), dt) + rvel.x(),
                         pos_y_.update(ep.y(), rvel.y() - vel.y(), dt) + rvel.y());
    if (vref.norm() > max_speed_) vref *= max_speed_ / vref.norm();

    // Speed loop in the heading frame -> tilt references. The derivative of the speed error uses
    // a filtered difference of the measured velocity (the estimate carries no acceleration).
    const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
    const Eigen::Vector2d ev_world = vref - vel.head<2>();
    const Eigen::Vector2d ev(cy * ev_world.x() + sy * ev_world.y(), -sy * ev_world.x() + cy * ev_world.y());
    const double alpha = dt / (accel_filter_s_ + dt);
    if (!have_prev_vel_) {
      prev_vel_ = vel.head<2>();
      have_prev_vel_ = true;
    }
    accel_est_ += alpha * ((vel.head<2>() - prev_vel_) / std::max(dt, 1e-6) - accel_est_);
    prev_vel_ = vel.head<2>();
    const Eigen::Vector2d ea_world = racc.head<2>() - accel_est_;
    const Eigen::Vector2d ea(cy * ea_world.x() + sy * ea_world.y(), -sy * ea_world.x() + cy * ea_world.y());
    // Positive pitch tilts thrust toward +x (forward); positive roll toward -y (right).
    // Not in the paper: the tilt (and tilt rate) that flies the reference's own acceleration, so
    // that a curved path is not followed late by the lag of every loop inside
    // (lib/control/flat_feedforward.hpp). Zero on steps and in hover.
    const control::FlatTilt ff = flat_ff_ ? ff_.update(racc, e.yaw, dt) : control::FlatTilt{};
    const double pitch_ref = std::clamp(spd_fwd_.update(ev.x(), ea.x(), dt) + ff.pitch, -max_tilt_, max_tilt_);
    const double roll_ref = std::clamp(-spd_left_.update(ev.y(), ea.y(), dt) + ff.roll, -max_tilt_, max_tilt_);

    // Altitude: sliding mode (eq. 19) with the climb rate of the reference clamped.
    const double vz_ref = std::clamp(rvel.z(), -max_vz_, max_vz_);
    double thrust = control::sliding_mode_altitude(smc_, v_.mass_kg, v_.gravity_mps2, rpos.z(), vz_ref,
                                                   racc.z(), pos.z(), vel.z(), e.roll, e.pitch);
    thrust = std::clamp(thrust, 0.0, max_thrust_);

    // Attitude P -> body rate references; rate P -> angular acceleration -> torque.
    const Eigen::Vector3d rate_ref(std::clamp(k_att_ * (roll_ref - e.roll) + ff.roll_rate, -max_rate_, max_rate_),
                                   std::clamp(k_att_ * (pitch_ref - e.pitch) + ff.pitch_rate, -max_rate_, max_rate_),
                                   std::clamp(k_att_yaw_ * control::wrap_pi(in.ref_yaw_rad - e.yaw), -max_rate_, max_rate_));
    const Eigen::Vector3d w = plugin::vec3(in.angular_velocity_radps);
    const Eigen::Vector3d gains(k_rate_, k_rate_, k_rate_yaw_);
    const Eigen::Vector3d alpha_cmd = gains.cwiseProduct(rate_ref - w);
    const Eigen::Vector3d jv(v_.inertia_kgm2[0], v_.inertia_kgm2[1], v_.inertia_kgm2[2]);
    const Eigen::Vector3d torque = jv.cwiseProduct(alpha_cmd) + w.cross(jv.cwiseProduct(w));

    out.count = 4;
    out.values[0] = thrust;
    out.values[1] = torque.x();
    out.values[2] = torque.y();
    out.values[3] = torque.z();
    for (uint32_t i = 0; i < out.count; ++i)
      if (!std::isfinite(out.values[i])) return FLIGHT_PLUGIN_ERROR;
    return FLIGHT_PLUGIN_OK;
  }

  // Bumpless: the speed integrators take the tilt the vehicle has now (less the feed-forward),
  // so the attitude loop asks for no sudden rate; the position integrators start empty.
  int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept override {
    (void)applied;
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    reset();
    const control::FlatTilt ff =
        flat_ff_ ? ff_.preset(plugin::vec3(in.ref_acceleration_mps2), e.yaw) : control::FlatTilt{};
    spd_fwd_.preset(e.pitch - ff.pitch, 0.0, 0.0);
    spd_left_.preset(-(e.roll - ff.roll), 0.0, 0.0);
    prev_vel_ = Eigen::Vector2d(in.velocity_mps[0], in.velocity_mps[1]);
    have_prev_vel_ = true;
    return FLIGHT_PLUGIN_OK;
  }

  void reset() noexcept override {
    pos_x_.reset();
    pos_y_.reset();
    spd_fwd_.reset();
    spd_left_.reset();
    accel_est_.setZero();
    have_prev_vel_ = false;
    ff_.reset();
  }

 private:
  flight_vehicle v_;
  Pid pos_x_, pos_y_, spd_fwd_, spd_left_;
  control::SlidingModeAltitudeGains smc_;
  double k_att_, k_att_yaw_, k_rate_, k_rate_yaw_, max_rate_;
  double max_tilt_, max_speed_, max_vz_, max_thrust_;
  double accel_filter_s_;
  bool flat_ff_ = true;
  control::FlatFeedforward ff_;
  Eigen::Vector2d prev_vel_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d accel_est_ = Eigen::Vector2d::Zero();
  bool have_prev_vel_ = false;
};

}  // namespace flight::plugins::pid_cascade

FLIGHT_PLUGIN_EXPORT(flight::plugins::pid_cascade::PidCascade, "pid_cascade", "1.0.0",
                     "Seed 000: rate/attitude/speed/position PID cascade (eq. 15), sliding-mode altitude (eq. 17-19)",
                     FLIGHT_OUTPUT_THRUST_TORQUE);
