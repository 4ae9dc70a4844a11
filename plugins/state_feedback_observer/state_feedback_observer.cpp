// state_feedback_observer: seed 001's controller (Alonso Garcia et al.).
//
//   attitude   hover linearisation (eq. 10-12, 16-17), state feedback with integral action on
//              roll, pitch, yaw (eq. 18-20) by pole placement, default poles -6.0, -6.2, ..., -7.6;
//              a reduced-order observer for the three angular rates fed by the measured angles and
//              the commanded torques (eq. 21), default poles -20, -25, -30
//   position   cascaded P velocity loops C_xdot = -0.1, C_ydot = 0.1 -> pitch / roll references,
//              P position loops C_x = C_y = 0.5 (eq. 22-23); vertical PI C_zdot = -201 (s + 0.8)/s
//              -> sum of rotor speeds (eq. 24), P C_z = 0.9 on altitude
//   discrete   every dynamic part (integrators, observer) by Tustin at the loop period; the paper
//              flies at 35 ms (flight-sitl --rate 28.57)
//
// Interpretation:
// - Frames. The paper's axes are ours turned by pi about x (its y and z point the other way, as
//   lib/model/vehicle_model.hpp notes), so roll is the same angle and pitch and yaw change sign.
//   Its gains are given in its frame (params keep the paper's numbers) and turned here:
//   C_xdot and C_ydot, and C_zdot, change sign (x'' = +g pitch, y'' = -g roll, z up); C_x, C_y and
//   C_z do not (both sides of a position loop flip together).
// - Inputs. The paper's attitude inputs are the four motor-speed deviations, for which B has rank
//   3; the design places the poles on body torques (B = [0; J^-1]) and flightd's mixer maps them
//   onto the rotors. The closed-loop poles are the same (tests/controllers checks both ways).
// - Units. C_zdot's output is the sum of rotor speeds (rad/s); it becomes a collective thrust
//   through the model, T = n k_th (w_bar + dw_sum / n)^2, which is eq. 24's linear gain at hover.
// - Observer. The estimate's angular velocity is ignored by default (use_measured_rates: false),
//   so that the observer's rates fly the vehicle as in the paper. Tustin makes the observer's rate
//   output depend on the same cycle's torque, and the torque on the rates: the plugin solves that
//   algebraic loop exactly (a 3 x 3 inverse computed in create()).
// - Reference. The paper integrates y - r with the reference entering only through the
//   integrators (eq. 18), which it notes leaves a lag on moving references; kept as printed. A
//   velocity feedforward from the mission's reference velocity is ours (velocity_feedforward).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/LU>

#include "flight/control/attitude.hpp"
#include "flight/control/attitude_observer_design.hpp"
#include "flight/control/flat_feedforward.hpp"
#include "flight/plugin.hpp"

namespace flight::plugins::state_feedback_observer {

using plugin::param;

namespace {

control::Poles poles_from(const YAML::Node& p, const char* key, const control::Poles& fallback) {
  if (!p || !p[key]) return fallback;
  const YAML::Node n = p[key];
  if (!n.IsSequence()) throw std::invalid_argument(std::string("'") + key + "' must be a list of poles");
  control::Poles out;
  for (const auto& e : n) {
    try {
      if (e.IsSequence() && e.size() == 2) out.emplace_back(e[0].as<double>(), e[1].as<double>());
      else out.emplace_back(e.as<double>(), 0.0);
    } catch (const YAML::Exception&) {
      throw std::invalid_argument(std::string("'") + key + "': a pole is a number or [re, im]");
    }
  }
  return out;
}

double finite(const YAML::Node& p, const char* key, double fallback) {
  const double v = param(p, key, fallback);
  if (!std::isfinite(v)) throw std::invalid_argument(std::string("'") + key + "' must be finite");
  return v;
}
double positive(const YAML::Node& p, const char* key, double fallback) {
  const double v = finite(p, key, fallback);
  if (v <= 0.0) throw std::invalid_argument(std::string("'") + key + "' must be positive");
  return v;
}

}  // namespace

class StateFeedbackObserver final : public plugin::Controller {
 public:
  explicit StateFeedbackObserver(const plugin::Design& d) : t_(d.period_s), v_(d.vehicle) {
    const YAML::Node& p = d.params;
    const YAML::Node att = p ? p["attitude"] : YAML::Node();
    const YAML::Node pos = p ? p["position"] : YAML::Node();
    const control::Poles fb = poles_from(att, "poles", {-6.0, -6.2, -6.4, -6.6, -6.8, -7.0, -7.2, -7.4, -7.6});
    const control::Poles ob = poles_from(att, "observer_poles", {-20.0, -25.0, -30.0});
    use_measured_rates_ = param(att, "use_measured_rates", false);
    const std::string ht = param<std::string>(att, "handover_torque", "blend");
    if (ht != "blend" && ht != "integral") throw std::invalid_argument("handover_torque must be blend or integral");
    torque_into_integrals_ = ht == "integral";
    max_tilt_ = positive(att, "max_tilt_rad", 0.35);
    if (!(v_.mass_kg > 0.0) || !(v_.k_thrust > 0.0) || v_.rotor_count < 1)
      throw std::invalid_argument("vehicle model: mass, k_thrust and rotor_count must be positive");
    const Eigen::Vector3d j(v_.inertia_kgm2[0], v_.inertia_kgm2[1], v_.inertia_kgm2[2]);
    if (!(j.minCoeff() > 0.0)) throw std::invalid_argument("vehicle model: inertia must be positive");
    const control::AttitudeObserverDesign a = control::design_attitude_observer(j, fb, ob, t_);

    k_ = a.K.leftCols(6);
    k_int_ = a.K.rightCols(3);
    ob_a_ = a.observer_discrete.A;
    ob_b_ = a.observer_discrete.B;
    ob_c_ = a.observer_discrete.C;
    const Eigen::Matrix<double, 3, 6> dd = a.observer_discrete.D;
    ob_dy_ = dd.leftCols(3);
    ob_du_ = dd.rightCols(3);
    // u = -K1 y - K2 w_hat - Ki xi with w_hat = Cd zeta + Dy y + Du u:
    // (I + K2 Du) u = -(K1 + K2 Dy) y - K2 Cd zeta - Ki xi.
    const Eigen::Matrix3d k2 = k_.rightCols<3>();
    const Eigen::Matrix3d loop = use_measured_rates_ ? Eigen::Matrix3d::Identity()
                                                     : Eigen::Matrix3d(Eigen::Matrix3d::Identity() + k2 * ob_du_);
    Eigen::FullPivLU<Eigen::Matrix3d> lu(loop);
    if (!lu.isInvertible()) throw std::invalid_argument("observer and feedback form a singular algebraic loop");
    loop_inv_ = lu.inverse();

    // Translational gains in the paper's frame, turned into ours (see the header comment).
    const double c_xdot = finite(pos, "c_xdot", -0.1), c_ydot = finite(pos, "c_ydot", 0.1);
    const double c_x = finite(pos, "c_x", 0.5), c_y = finite(pos, "c_y", 0.5);
    const double c_zdot = finite(pos, "c_zdot_gain", -201.0), c_zdot_zero = finite(pos, "c_zdot_zero", 0.8);
    const double c_z = finite(pos, "c_z", 0.9);
    k_vx_ = -c_xdot;
    k_vy_ = -c_ydot;
    k_x_ = c_x;
    k_y_ = c_y;
    k_vz_ = -c_zdot;
    a_vz_ = c_zdot_zero;
    k_z_ = c_z;
    if (!(k_vx_ > 0.0) || !(k_vy_ < 0.0) || !(k_x_ > 0.0) || !(k_y_ > 0.0) || !(k_vz_ > 0.0) || !(a_vz_ >= 0.0) ||
        !(k_z_ > 0.0))
      throw std::invalid_argument("translational gains have the wrong sign for a stable loop "
                                  "(paper's frame: c_xdot < 0, c_ydot > 0, c_x, c_y > 0, c_zdot_gain < 0, c_z > 0)");
    feedforward_ = param(pos, "velocity_feedforward", true);
    accel_feedforward_ = param(pos, "acceleration_feedforward", true);
    ff_ = control::FlatFeedforward(v_.gravity_mps2, max_tilt_);
    max_speed_ = positive(pos, "max_speed_mps", 2.0);
    max_climb_ = positive(pos, "max_climb_mps", 1.5);
    hover_radps_ = std::sqrt(v_.mass_kg * v_.gravity_mps2 / (v_.rotor_count * v_.k_thrust));
    max_thrust_ = 0.95 * v_.rotor_count * v_.k_thrust * v_.rotor_speed_max_radps * v_.rotor_speed_max_radps;
    max_dw_sum_ = v_.rotor_count * (v_.rotor_speed_max_radps - hover_radps_);
    reset();
  }

  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    const Eigen::Vector3d p = plugin::vec3(in.position_m), v = plugin::vec3(in.velocity_mps);
    const Eigen::Vector3d rp = plugin::vec3(in.ref_position_m), rv = plugin::vec3(in.ref_velocity_mps);
    if ((in.flags & FLIGHT_INPUT_ON_GROUND) != 0) reset();

    // Position P -> velocity reference (world), velocity P -> tilt reference (heading frame).
    Eigen::Vector2d vref(k_x_ * (rp.x() - p.x()), k_y_ * (rp.y() - p.y()));
    if (feedforward_) vref += rv.head<2>();
    if (vref.norm() > max_speed_) vref *= max_speed_ / vref.norm();
    const Eigen::Vector2d evw = vref - v.head<2>();
    const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
    const double ev_fwd = cy * evw.x() + sy * evw.y(), ev_left = -sy * evw.x() + cy * evw.y();
    // Not in the paper: the tilt (and tilt rate) that flies the reference's own acceleration
    // (lib/control/flat_feedforward.hpp), so that a curved path is not followed only through the
    // velocity error and the attitude integrators.
    const control::FlatTilt ff =
        accel_feedforward_ ? ff_.update(plugin::vec3(in.ref_acceleration_mps2), e.yaw, in.dt_s) : control::FlatTilt{};
    const double pitch_ref = std::clamp(k_vx_ * ev_fwd + ff.pitch, -max_tilt_, max_tilt_);
    const double roll_ref = std::clamp(k_vy_ * ev_left + ff.roll, -max_tilt_, max_tilt_);

    // Altitude P -> climb rate; PI (Tustin) -> sum of rotor speeds -> thrust.
    double vz_ref = k_z_ * (rp.z() - p.z());
    if (feedforward_) vz_ref += rv.z();
    vz_ref = std::clamp(vz_ref, -max_climb_, max_climb_);
    const double evz = vz_ref - v.z();
    const double vz_int = vz_int_ + 0.5 * t_ * (evz + prev_evz_);
    double dw_sum = k_vz_ * (evz + a_vz_ * vz_int);
    const bool sat_z = std::abs(dw_sum) > max_dw_sum_;
    if (!sat_z) {  // integrate only while the output is usable: no wind-up at the limits
      vz_int_ = vz_int;
      prev_evz_ = evz;
    }
    dw_sum = std::clamp(dw_sum, -max_dw_sum_, max_dw_sum_);
    const double w_each = std::max(0.0, hover_radps_ + dw_sum / v_.rotor_count);
    const double thrust = std::min(v_.rotor_count * v_.k_thrust * w_each * w_each, max_thrust_);

    // Attitude: integral of y - r (Tustin), observer, state feedback.
    const Eigen::Vector3d r(roll_ref, pitch_ref, in.ref_yaw_rad);
    const Eigen::Vector3d y(e.roll, e.pitch, in.ref_yaw_rad + control::wrap_pi(e.yaw - in.ref_yaw_rad));
    const Eigen::Vector3d err = y - r;
    xi_ += 0.5 * t_ * (err + prev_err_);
    prev_err_ = err;
    // Eq. 18-20 let the reference in only through the integrators, which follow a moving tilt
    // late; the feed-forward part of it also enters the state feedback, as the state the
    // vehicle should be in (at that state the term is zero, so a held tilt needs no integral).
    const Eigen::Vector3d x_ff(ff.roll, ff.pitch, 0.0), w_ff(ff.roll_rate, ff.pitch_rate, 0.0);
    Eigen::Vector3d torque, rates;
    const Eigen::Matrix3d k1 = k_.leftCols<3>(), k2 = k_.rightCols<3>();
    if (use_measured_rates_) {
      rates = plugin::vec3(in.angular_velocity_radps);
      torque.noalias() = -(k1 * (y - x_ff) + k2 * (rates - w_ff) + k_int_ * xi_);
    } else {
      const Eigen::Vector3d known = ob_c_ * zeta_ + ob_dy_ * y;  // rate estimate without the u term
      torque.noalias() = loop_inv_ * (-(k1 * (y - x_ff) + k2 * (known - w_ff) + k_int_ * xi_));
      rates.noalias() = known + ob_du_ * torque;
      Eigen::Matrix<double, 6, 1> w;
      w << y, torque;
      zeta_ = ob_a_ * zeta_ + ob_b_ * w;
    }
    rates_hat_ = rates;

    out.count = 4;
    out.values[0] = thrust;
    out.values[1] = torque.x();
    out.values[2] = torque.y();
    out.values[3] = torque.z();
    for (uint32_t i = 0; i < out.count; ++i)
      if (!std::isfinite(out.values[i])) return FLIGHT_PLUGIN_ERROR;
    return sat_z ? FLIGHT_PLUGIN_SATURATED : FLIGHT_PLUGIN_OK;
  }

  // Bumpless: the vertical integrator takes the applied thrust (a trim, it persists) and the
  // observer starts from the measured rates. The attitude integrators start empty by default
  // (handover_torque: blend): the torque difference at a switch is a transient of two different
  // laws, and stored in the integrators it stays for their whole settling time (swaps onto a
  // circle deviated 2.4-2.9 cm that way, 0.3-0.6 cm with flightd fading the difference out over
  // swap.blend_s). handover_torque: integral solves them for the applied torques instead.
  int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept override {
    reset();
    if (applied.count >= 4 && k_vz_ * a_vz_ > 0.0) {
      const double w_each = std::sqrt(std::max(0.0, applied.values[0]) / (v_.rotor_count * v_.k_thrust));
      vz_int_ = (w_each - hover_radps_) * v_.rotor_count / (k_vz_ * a_vz_);
    }
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    const Eigen::Vector3d y(e.roll, e.pitch, e.yaw);
    const Eigen::Vector3d w = plugin::vec3(in.angular_velocity_radps);
    if (applied.count >= 4 && torque_into_integrals_) {
      const Eigen::Vector3d tau(applied.values[1], applied.values[2], applied.values[3]);
      // With the observer, step() solves tau = -(K1 y + K2 (w + Du tau) + Ki xi) for tau.
      const Eigen::Matrix3d k2 = k_.rightCols<3>();
      const Eigen::Vector3d loop_tau = use_measured_rates_ ? tau : Eigen::Vector3d(tau + k2 * ob_du_ * tau);
      const control::FlatTilt ff =
          accel_feedforward_ ? ff_.preset(plugin::vec3(in.ref_acceleration_mps2), e.yaw) : control::FlatTilt{};
      const Eigen::Vector3d x_ff(ff.roll, ff.pitch, 0.0);
      Eigen::FullPivLU<Eigen::Matrix3d> lu(k_int_);
      if (lu.isInvertible()) xi_ = lu.solve(-loop_tau - k_.leftCols<3>() * (y - x_ff) - k2 * w);
    }
    // zeta such that Cd zeta + Dy y = w (ignoring the torque term, which is small at handover).
    Eigen::FullPivLU<Eigen::Matrix3d> lc(ob_c_);
    if (lc.isInvertible()) zeta_ = lc.solve(w - ob_dy_ * y);
    return FLIGHT_PLUGIN_OK;
  }

  void reset() noexcept override {
    xi_.setZero();
    prev_err_.setZero();
    zeta_.setZero();
    vz_int_ = prev_evz_ = 0.0;
    rates_hat_.setZero();
    ff_.reset();
  }

 private:
  double t_;
  flight_vehicle v_;
  bool use_measured_rates_ = false, feedforward_ = true, accel_feedforward_ = true, torque_into_integrals_ = false;
  double max_tilt_, max_speed_, max_climb_;
  double k_vx_, k_vy_, k_x_, k_y_, k_vz_, a_vz_, k_z_;
  double hover_radps_, max_thrust_, max_dw_sum_;
  Eigen::Matrix<double, 3, 6> k_;
  Eigen::Matrix3d k_int_, ob_a_, ob_c_, ob_dy_, ob_du_, loop_inv_;
  Eigen::Matrix<double, 3, 6> ob_b_;
  Eigen::Vector3d xi_, prev_err_, zeta_, rates_hat_;
  double vz_int_ = 0.0, prev_evz_ = 0.0;
  control::FlatFeedforward ff_;
};

}  // namespace flight::plugins::state_feedback_observer

FLIGHT_PLUGIN_EXPORT(flight::plugins::state_feedback_observer::StateFeedbackObserver, "state_feedback_observer",
                     "1.0.0",
                     "Seed 001: attitude state feedback + integral action + reduced-order observer (eq. 16-21), "
                     "P/PI translational cascade (eq. 22-24), Tustin",
                     FLIGHT_OUTPUT_THRUST_TORQUE);
