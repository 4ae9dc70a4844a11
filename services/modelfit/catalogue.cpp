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
