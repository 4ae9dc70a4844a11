#include "catalogue.hpp"

#include <algorithm>
#include <cmath>

namespace flight::modelfit {

namespace fm = flight::model;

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
               {{"tau_up_s", 1e-3, 0.5}, {"tau_down_s", 1e-3, 0.5}},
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
               {{"scale", 0.3, 3.0}},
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
  for (auto& e : c)
    if (e.name == "thrust_scale" || e.name == "mass_error") e.group = "thrust_to_weight";
  return c;
}

}  // namespace flight::modelfit
