// lqr: seed 004's discrete LQR about hover (Hindsborg, Bordalba, Val).
//
//   model   12 states x = [x y z, phi theta psi, v_x v_y v_z, w_x w_y w_z], inputs the deviations
//           of the squared rotor speeds Omega_i^2 from hover (eq. 5-8; lib/control/hover_model.hpp
//           gives the signs in our ENU/FLU frames), built from the vehicle model in create()
//   c2d     zero-order hold at the loop period (eq. 9)
//   gain    K_d = (B'SB + R)^-1 B'SA with S from the DARE (eq. 11-12), solved by structure-preserving
//           doubling; the residual and the closed loop are checked, or create() fails
//   Q, R    Bryson's rule (eq. 13-14): Q_ii = alpha_i^2 / x_i,max^2, R_ii = beta_i^2 / u_i,max^2,
//           with the paper's choices as defaults: alpha = 0 on v_x, v_y, v_z and the three rates,
//           the largest alpha on roll, pitch, yaw
//   law     u[n] = -K_d (x[n] - x_ref[n]) (Fig. 3), x_ref = [ref position, 0 0 ref yaw, ref velocity, 0]
//
// Interpretation: the paper's inputs are Omega_i^2; the plugin keeps them for the design (so R is
// the paper's) and multiplies the gain by the allocation matrix, u_wrench = M K_d, so that the
// output is collective thrust and body torques around the hover thrust and flightd mixes them.
// Gravity is "not considered in the design" (paper): here the hover thrust m g is the operating
// point the deviation is added to. The linearisation assumes yaw 0; the horizontal errors are
// turned into the heading frame so that the same gain holds at any yaw. Optional integral action
// (not in the paper) adds three states, the integrals of the position error, to the design.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "flight/control/attitude.hpp"
#include "flight/control/flat_feedforward.hpp"
#include "flight/control/hover_lqr.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight/plugin.hpp"

namespace flight::plugins::lqr {

using plugin::param;

namespace {

constexpr int kNx = 12;
constexpr int kNi = 3;  // integral states (position error), optional

double positive(const YAML::Node& p, const char* key, double fallback) {
  const double v = param(p, key, fallback);
  if (!std::isfinite(v) || v <= 0.0) throw std::invalid_argument(std::string("'") + key + "' must be positive");
  return v;
}
double non_negative(const YAML::Node& p, const char* key, double fallback) {
  const double v = param(p, key, fallback);
  if (!std::isfinite(v) || v < 0.0) throw std::invalid_argument(std::string("'") + key + "' must be >= 0");
  return v;
}

model::VehicleModel to_model(const flight_vehicle& v) {
  model::VehicleModel m;
  m.mass_kg = v.mass_kg;
  m.gravity_mps2 = v.gravity_mps2;
  m.arm_length_m = v.arm_length_m;
  m.inertia_kgm2 = Eigen::Vector3d(v.inertia_kgm2[0], v.inertia_kgm2[1], v.inertia_kgm2[2]);
  m.k_thrust = v.k_thrust;
  m.k_drag = v.k_drag;
  m.motor_time_constant_s = v.motor_time_constant_s;
  m.rotor_speed_min_radps = v.rotor_speed_min_radps;
  m.rotor_speed_max_radps = v.rotor_speed_max_radps;
  m.rotor_count = static_cast<int>(v.rotor_count);
  m.layout = v.layout == 1 ? model::RotorLayout::x : model::RotorLayout::plus;
  if (m.rotor_count < 4 || m.rotor_count > model::kMaxRotors) throw std::invalid_argument("rotor_count must be 4..8");
  const std::string bad = model::validate(m);
  if (!bad.empty()) throw std::invalid_argument("vehicle model: " + bad);
  return m;
}

}  // namespace

class Lqr final : public plugin::Controller {
 public:
  explicit Lqr(const plugin::Design& d) : period_(d.period_s) {
    const model::VehicleModel m = to_model(d.vehicle);
    const YAML::Node& p = d.params;
    const YAML::Node mx = p ? p["max"] : YAML::Node();
    const YAML::Node w = p ? p["weight"] : YAML::Node();
    const YAML::Node integ = p ? p["integral"] : YAML::Node();
    control::HoverLqrSettings s;
    s.max_position_m = positive(mx, "position_m", s.max_position_m);
    s.max_angle_rad = positive(mx, "angle_rad", s.max_angle_rad);
    s.max_velocity_mps = positive(mx, "velocity_mps", s.max_velocity_mps);
    s.max_rate_radps = positive(mx, "rate_radps", s.max_rate_radps);
    s.max_input = non_negative(mx, "omega2_rad2ps2", 0.0);
    s.weight_position = non_negative(w, "position", s.weight_position);
    s.weight_altitude = non_negative(w, "altitude", s.weight_position);
    s.weight_angle = non_negative(w, "angle", s.weight_angle);
    s.weight_yaw = non_negative(w, "yaw", s.weight_angle);
    s.weight_velocity = non_negative(w, "velocity", s.weight_velocity);
    s.weight_rate = non_negative(w, "rate", s.weight_rate);
    s.weight_input = positive(w, "input", s.weight_input);
    s.integral = param(integ, "enabled", false);
    s.max_integral_m_s = positive(integ, "max_m_s", s.max_integral_m_s);
    s.weight_integral = non_negative(integ, "weight", s.weight_integral);
    integral_ = s.integral;
    max_int_ = s.max_integral_m_s;
    flat_ff_ = param(p ? p["reference"] : YAML::Node(), "acceleration_feedforward", true);
    ff_ = control::FlatFeedforward(m.gravity_mps2, positive(mx, "angle_rad", s.max_angle_rad));
    max_thrust_ = 0.95 * m.rotor_count * m.k_thrust * m.rotor_speed_max_radps * m.rotor_speed_max_radps;
    hover_thrust_ = m.mass_kg * m.gravity_mps2;
    const control::HoverLqr lqr = control::design_hover_lqr({m.mass_kg, m.gravity_mps2, m.inertia_kgm2},
                                                            m.allocation(), period_, s, m.hover_rotor_speed(),
                                                            m.rotor_speed_max_radps);
    k_ = lqr.K_wrench.leftCols(kNx);
    k_int_.setZero();
    if (integral_) k_int_ = lqr.K_wrench.rightCols(kNi);
  }

  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept override {
    const control::Euler e = control::euler_zyx(plugin::attitude(in));
    const double cy = std::cos(e.yaw), sy = std::sin(e.yaw);
    // Errors x - x_ref, horizontal parts in the heading frame (the model's yaw-zero axes).
    const Eigen::Vector3d ep = plugin::vec3(in.position_m) - plugin::vec3(in.ref_position_m);
    const Eigen::Vector3d ev = plugin::vec3(in.velocity_mps) - plugin::vec3(in.ref_velocity_mps);
    Eigen::Matrix<double, kNx, 1> x;
    x << cy * ep.x() + sy * ep.y(), -sy * ep.x() + cy * ep.y(), ep.z(), e.roll, e.pitch,
        control::wrap_pi(e.yaw - in.ref_yaw_rad), cy * ev.x() + sy * ev.y(), -sy * ev.x() + cy * ev.y(), ev.z(),
        in.angular_velocity_radps[0], in.angular_velocity_radps[1], in.angular_velocity_radps[2];
    // Not in seed 004, whose references are positions: the tilt and tilt rate that fly the
    // reference's acceleration are where the state should be (lib/control/flat_feedforward.hpp),
    // so the law does not fight the tilt a curved path needs. Zero in hover and on steps.
    if (flat_ff_) {
      const control::FlatTilt ff = ff_.update(plugin::vec3(in.ref_acceleration_mps2), e.yaw, in.dt_s);
      x[3] -= ff.roll;
      x[4] -= ff.pitch;
      x[9] -= ff.roll_rate;
      x[10] -= ff.pitch_rate;
    }
    const bool on_ground = (in.flags & FLIGHT_INPUT_ON_GROUND) != 0;
    if (integral_) {
      if (on_ground) xi_.setZero();
      else xi_ += period_ * x.head<3>();
      xi_ = xi_.cwiseMax(-max_int_).cwiseMin(max_int_);
    }
    Eigen::Vector4d u;
    u.noalias() = -k_ * x;
    u.noalias() -= k_int_ * xi_;
    u[0] += hover_thrust_;
    int32_t rc = FLIGHT_PLUGIN_OK;
    if (u[0] < 0.0 || u[0] > max_thrust_) {
      u[0] = std::clamp(u[0], 0.0, max_thrust_);
      rc = FLIGHT_PLUGIN_SATURATED;
    }
    out.count = 4;
    for (int i = 0; i < 4; ++i) {
      out.values[i] = u[i];
      if (!std::isfinite(u[i])) return FLIGHT_PLUGIN_ERROR;
    }
    return rc;
  }

  // Bumpless as far as a static gain allows: the integral takes what the applied thrust and the
  // new law disagree by, along z, so the collective thrust does not jump.
  int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept override {
    reset();
    if (flat_ff_) ff_.preset(plugin::vec3(in.ref_acceleration_mps2), control::euler_zyx(plugin::attitude(in)).yaw);
    if (!integral_ || applied.count < 1 || std::abs(k_int_(0, 2)) < 1e-12) return FLIGHT_PLUGIN_OK;
    // The next step() adds the same T e to the integral as this trial does, so the offset that
    // makes the trial's thrust the applied one is the integral's starting value.
    flight_plugin_output trial{};
    trial.struct_size = sizeof(trial);
    step(in, trial);
    xi_.setZero();
    xi_.z() = std::clamp((trial.values[0] - applied.values[0]) / k_int_(0, 2), -max_int_, max_int_);
    return FLIGHT_PLUGIN_OK;
  }

  void reset() noexcept override {
    xi_.setZero();
    ff_.reset();
  }

 private:
  double period_;
  bool integral_ = false, flat_ff_ = true;
  control::FlatFeedforward ff_;
  double max_thrust_ = 0.0, hover_thrust_ = 0.0, max_int_ = 0.0;
  Eigen::Matrix<double, 4, kNx> k_;
  Eigen::Matrix<double, 4, kNi> k_int_;
  Eigen::Vector3d xi_ = Eigen::Vector3d::Zero();
};

}  // namespace flight::plugins::lqr

FLIGHT_PLUGIN_EXPORT(flight::plugins::lqr::Lqr, "lqr", "1.0.0",
                     "Seed 004: discrete LQR about hover (eq. 5-12), Q and R by Bryson's rule (eq. 13-14)",
                     FLIGHT_OUTPUT_THRUST_TORQUE);
