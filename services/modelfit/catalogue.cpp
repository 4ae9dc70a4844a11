#include "catalogue.hpp"

#include <algorithm>
#include <cmath>

namespace flight::modelfit {

namespace fm = flight::model;

namespace {

std::string needs_motion(const Replay& r) {
  double v2 = 0;
  size_t n = 0;
  for (size_t k = 0; k < r.n; ++k)
    if (r.valid[k]) v2 += r.v_body[k].squaredNorm(), ++n;
  return n && std::sqrt(v2 / static_cast<double>(n)) > 0.05 ? "" : "the vehicle hardly moved (rms speed < 0.05 m/s)";
}

std::string always(const Replay&) { return {}; }

// The second half of the catalogue (the first six are in catalogue() below): quadratic drag,
// centre-of-gravity offset, battery sag, rotor inertia, wind and a weak motor.
void add_second_catalogue(const fm::VehicleModel& m, std::vector<EffectSpec>& c) {
  const double rho = m.effects.quadratic_drag.air_density_kgpm3;
  c.push_back({"quadratic_drag",
               "airframe drag quadratic in the body airspeed, F_i = -1/2 rho (C_D S)_i |v_i| v_i (seed 000 eq. 8)",
               {{"cd_area_x_m2", 0.0, 1.0}, {"cd_area_y_m2", 0.0, 1.0}, {"cd_area_z_m2", 0.0, 1.0},
                {"air_density_kgpm3", rho, rho, rho, true}},
               {{0.01, 0.01, 0.01, rho}},
               [](const double* p, fm::ModelEffects& e) { e.quadratic_drag = {true, p[0], p[1], p[2], p[3]}; },
               needs_motion, {}});
  const double arm = m.arm_length_m;
  c.push_back({"cog_offset",
               "centre of gravity at (x, y) from the rotors' centre: extra torque (-y T, x T, 0)",
               {{"x_m", -0.5 * arm, 0.5 * arm}, {"y_m", -0.5 * arm, 0.5 * arm}},
               {{0.0, 0.0}},
               [](const double* p, fm::ModelEffects& e) { e.cog_offset = {true, p[0], p[1]}; },
               always, {}});
  const auto& b = m.effects.battery_sag;
  c.push_back({"battery_sag",
               "command-to-speed gain 1 - loss_per_ah q, q the charge drawn (from the shaft power sum k_d w^3)",
               {{"loss_per_ah", 0.0, 5.0},
                {"pack_voltage_v", b.pack_voltage_v, b.pack_voltage_v, b.pack_voltage_v, true},
                {"efficiency", b.efficiency, b.efficiency, b.efficiency, true}},
               {{0.05, b.pack_voltage_v, b.efficiency}},
               [](const double* p, fm::ModelEffects& e) { e.battery_sag = {true, p[0], p[1], p[2]}; },
               always, {}});
  c.push_back({"rotor_gyro",
               "rotor inertia J_r: reaction torque J_r sum(s_i w_i') on yaw and gyroscopic torque J_r W (w_y, -w_x)",
               {{"rotor_inertia_kgm2", 0.0, 0.1 * m.inertia_kgm2.z()}},
               {{1e-5}},
               [](const double* p, fm::ModelEffects& e) { e.rotor_gyro = {true, p[0]}; },
               always, {}});
  // Only the mean horizontal wind is fitted: gusts are a random process (they stay in the residual)
  // and a vertical wind trades against thrust_scale through dz.
  c.push_back({"wind",
               "the drag effects act on the airspeed v - (vx, vy, 0), a constant horizontal wind",
               {{"vx_mps", -15.0, 15.0}, {"vy_mps", -15.0, 15.0}},
               {{0.0, 0.0}},
               [](const double* p, fm::ModelEffects& e) { e.wind = {true, p[0], p[1], 0.0, 0.0, 1.0, 1}; },
               needs_motion, {}, {"rotor_drag", "quadratic_drag"}});
  // The motor is a choice among n, made by fitting each one's gain and keeping the best.
  std::vector<std::vector<double>> starts;
  for (int i = 1; i <= m.rotor_count; ++i) starts.push_back({static_cast<double>(i), 0.95});
  c.push_back({"weak_motor",
               "one motor reaches gain * its commanded speed",
               {{"motor", 1.0, static_cast<double>(m.rotor_count), 0.0, true}, {"gain", 0.2, 1.5, 1.0}},
               starts,
               [](const double* p, fm::ModelEffects& e) { e.weak_motor = {true, static_cast<int>(std::lround(p[0])), p[1]}; },
               always, {}});
}

// Ranges a real vehicle of the model's size can have, where they are narrower than the fit's
// bounds. The fit keeps its wide bounds (a start must be able to travel), but an effect whose
// parameter ends outside these is refused: on the nominal plant, flown through the stack with
// yaw steps, rotor_gyro was named with J_r = 1.5e-8 kg m^2, a thousandth of any real rotor's.
void set_plausible_ranges(const fm::VehicleModel& m, std::vector<EffectSpec>& c) {
  const double pi = 3.14159265358979323846;
  const double n = std::max(2, m.rotor_count), arm = m.arm_length_m, mass = m.mass_kg;
  // Rotors that do not overlap: radius at most arm sin(pi / n).
  const double r_max = arm * std::sin(pi / n);
  auto range = [&](const std::string& effect, const std::string& param, double lo, double hi, const std::string& why) {
    for (auto& e : c)
      if (e.name == effect)
        for (auto& p : e.params)
          if (p.name == param) {
            p.plausible_lower = lo;
            p.plausible_upper = hi;
            p.plausible_why = why;
          }
  };
  // A rotor (propeller and motor bell) of 0.2-5 % of the vehicle's mass and a radius of 0.3-1
  // r_max: between a thin rod m R^2 / 12 about its centre at the small end and a disc m R^2 / 2.
  range("rotor_gyro", "rotor_inertia_kgm2", 0.002 * mass * std::pow(0.3 * r_max, 2) / 12.0, 0.05 * mass * r_max * r_max / 2.0,
        "a rotor of 0.2-5 % of the mass and radius up to arm sin(pi/n)");
  // A centre of gravity 0.15 arm off the rotors' centre already needs opposite rotors at 1.9 : 1.
  for (const char* axis : {"x_m", "y_m"}) range("cog_offset", axis, -0.15 * arm, 0.15 * arm, "within 0.15 arm of the rotors' centre");
  // A model 25 % too heavy at most, a payload at most what the rotors can lift at 80 % speed.
  const double lift = n * m.k_thrust * std::pow(0.8 * m.rotor_speed_max_radps, 2) / m.gravity_mps2;
  range("mass_error", "payload_kg", -0.25 * mass, std::clamp(lift - mass, 0.0, 2.0 * mass),
        "-25 % of the mass to what the rotors lift at 80 % speed");
  range("ground_effect", "rotor_radius_m", 0.2 * r_max, 1.5 * r_max, "0.2-1.5 times arm sin(pi/n)");
  // Rotor drag of multirotors is 0.1-1 1/s; a quadratic drag area at most C_D 1.5 on the frame's span.
  for (const char* axis : {"dx_per_s", "dy_per_s", "dz_per_s"}) range("rotor_drag", axis, 0.0, 3.0, "at most 3 1/s");
  for (const char* axis : {"cd_area_x_m2", "cd_area_y_m2", "cd_area_z_m2"})
    range("quadratic_drag", axis, 0.0, 1.5 * 4.0 * arm * arm, "at most C_D 1.5 on (2 arm)^2");
  for (const char* tau : {"tau_up_s", "tau_down_s"}) range("motor_lag", tau, 1e-3, 0.25, "a rotor settles within 0.25 s");
  range("weak_motor", "gain", 0.3, 1.3, "one motor at 30-130 % of its command");
}

}  // namespace

std::vector<EffectSpec> catalogue(const fm::VehicleModel& m) {
  const double tau0 = m.motor_time_constant_s;
  std::vector<EffectSpec> c;
  c.push_back({"rotor_drag",
               "drag acceleration linear in body velocity, a_d = -R diag(dx, dy, dz) R^T v (Faessler et al., RA-L 2018)",
               {{"dx_per_s", 0.0, 5.0}, {"dy_per_s", 0.0, 5.0}, {"dz_per_s", 0.0, 5.0}},
               {{0.1, 0.1, 0.1}},
               [](const double* p, fm::ModelEffects& e) { e.rotor_drag = {true, p[0], p[1], p[2]}; },
               [](const Replay& r) -> std::string {
                 double v2 = 0;
                 size_t n = 0;
                 for (size_t k = 0; k < r.n; ++k)
                   if (r.valid[k]) v2 += r.v_body[k].squaredNorm(), ++n;
                 return n && std::sqrt(v2 / static_cast<double>(n)) > 0.05 ? "" : "the vehicle hardly moved (rms speed < 0.05 m/s)";
               }, {}});
  c.push_back({"motor_lag",
               "first-order rotor response w' = (c - w) / tau, tau_up speeding up, tau_down slowing down",
               {{"tau_up_s", 1e-3, 0.5, tau0}, {"tau_down_s", 1e-3, 0.5, tau0}},
               {{0.5 * tau0, 0.5 * tau0}, {2.0 * tau0, 2.0 * tau0}, {5.0 * tau0, 5.0 * tau0}, {0.03, 0.03}},
               [](const double* p, fm::ModelEffects& e) { e.motor_lag = {true, p[0], p[1]}; },
               [](const Replay&) { return std::string(); }, {}});
  c.push_back({"transport_delay",
               "the rotors follow the command sent delay_s earlier, c(t - L)",
               {{"delay_s", 0.0, 0.25}},
               {{0.004}, {0.015}, {0.04}, {0.1}},
               [](const double* p, fm::ModelEffects& e) { e.transport_delay = {true, p[0]}; },
               [](const Replay&) { return std::string(); }, {}});
  c.push_back({"thrust_scale",
               "every rotor force is scale * k_th w^2 (thrust and roll/pitch torque; yaw torque unchanged)",
               {{"scale", 0.3, 3.0, 1.0}},
               {{1.0}},
               [](const double* p, fm::ModelEffects& e) { e.thrust_scale = {true, p[0]}; },
               [](const Replay&) { return std::string(); }, {}});
  c.push_back({"mass_error",
               "an unmodelled payload: true mass m + payload_kg, inertia unchanged",
               {{"payload_kg", -0.5 * m.mass_kg, 2.0 * m.mass_kg}},
               {{0.0}},
               [](const double* p, fm::ModelEffects& e) { e.mass_error = {true, p[0]}; },
               [](const Replay&) { return std::string(); }, {}});
  const double arm = m.arm_length_m;
  c.push_back({"ground_effect",
               "in-ground-effect thrust T_IGE/T_OGE = 1 / (1 - (R / 4z)^2) (Cheeseman and Bennett 1955)",
               {{"rotor_radius_m", 1e-3, 2.0 * arm}},
               {{0.01}, {0.3 * arm}, {0.8 * arm}},
               [](const double* p, fm::ModelEffects& e) { e.ground_effect = {true, p[0]}; },
               [arm](const Replay& r) -> std::string {
                 // Below about two rotor radii the effect is a per cent or more; above four it is noise.
                 size_t low = 0;
                 for (size_t k = 0; k < r.n; ++k)
                   if (r.valid[k] && r.z_mid[k] < 2.0 * arm) ++low;
                 return low >= 20 ? "" : "the vehicle never flew below " + std::to_string(2.0 * arm) + " m";
               }, {}});
  add_second_catalogue(m, c);
  for (auto& e : c) {
    if (e.name == "thrust_scale" || e.name == "mass_error") e.group = "thrust_to_weight";
    // Without recorded speeds both make a roll/pitch torque proportional to the thrust; only the
    // weak motor also changes the yaw torque and the collective thrust. With one in the set the
    // other merely trades against it.
    if (e.name == "weak_motor" || e.name == "cog_offset") e.group = "torque_imbalance";
  }
  set_plausible_ranges(m, c);
  auto alike = [&](const std::string& a, const std::string& b) {
    for (auto& e : c) {
      if (e.name == a) e.look_alikes.push_back(b);
      if (e.name == b) e.look_alikes.push_back(a);
    }
  };
  alike("thrust_scale", "mass_error");
  alike("motor_lag", "transport_delay");
  alike("rotor_drag", "quadratic_drag");
  alike("weak_motor", "cog_offset");
  alike("battery_sag", "thrust_scale");
  alike("rotor_gyro", "motor_lag");
  alike("wind", "rotor_drag");
  return c;
}

}  // namespace flight::modelfit
