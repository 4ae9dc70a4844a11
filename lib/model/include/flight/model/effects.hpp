#pragma once
// Physics the nominal vehicle model leaves out, as the `effects:` section of the model file. Each
// effect is off by default and has physical parameters. The simulator (RigidBodyPlant) applies the
// enabled ones, so a truth plant can carry physics the controllers were not designed for; flight-fit
// fits the same formulas to recordings and writes them back here. Both use the functions below, so
// what is simulated and what is fitted cannot drift apart.
//
// Notation: m nominal mass, R body-to-world rotation, v world velocity, T = k_th sum(w_i^2) the
// nominal collective thrust, z the height above the ground (world z).
#include <algorithm>
#include <cmath>
#include <string>
#include <Eigen/Core>

namespace flight::model {

// Linear rotor drag, Faessler, Franchi, Scaramuzza, "Differential flatness of quadrotor dynamics
// subject to rotor drag", RA-L 2018, eq. 2: the drag acceleration is a_d = -R D R^T v with
// D = diag(dx, dy, dz) in 1/s (blade flapping and induced drag, proportional to the body velocity).
struct RotorDrag {
  bool enabled = false;
  double dx_per_s = 0.0, dy_per_s = 0.0, dz_per_s = 0.0;
};

// First-order rotor speed response w' = (c - w) / tau, with tau_up when speeding up and tau_down
// when slowing down (a brushed or ESC-limited motor brakes more slowly than it accelerates). When
// enabled it replaces the nominal motor_time_constant_s.
struct MotorLag {
  bool enabled = false;
  double tau_up_s = 0.02, tau_down_s = 0.02;
};

// Pure delay on the command path (bus, ESC firmware): the rotors see the command sent delay_s ago.
struct TransportDelay {
  bool enabled = false;
  double delay_s = 0.0;
};

// The thrust coefficient is k_th * scale (a worn or different propeller, air density). Scales every
// rotor force, hence the collective thrust and the roll and pitch torques; the yaw (drag) torque
// is left as it is.
struct ThrustScale {
  bool enabled = false;
  double scale = 1.0;
};

// An unmodelled payload at the centre of gravity: the true mass is m + payload_kg (inertia as is).
struct MassError {
  bool enabled = false;
  double payload_kg = 0.0;
};

// In-ground-effect thrust, Cheeseman and Bennett, "The effect of the ground on a helicopter rotor
// in forward flight", ARC R&M 3021, 1955: T_IGE / T_OGE = 1 / (1 - (R / 4z)^2) for a rotor of
// radius R at height z. The formula is used down to z = R / 2 (ratio 4/3) and held there below, where
// it would diverge and where the vehicle sits on its legs anyway.
struct GroundEffect {
  bool enabled = false;
  double rotor_radius_m = 0.1;
};

struct ModelEffects {
  RotorDrag rotor_drag;
  MotorLag motor_lag;
  TransportDelay transport_delay;
  ThrustScale thrust_scale;
  MassError mass_error;
  GroundEffect ground_effect;

  [[nodiscard]] bool any() const {
    return rotor_drag.enabled || motor_lag.enabled || transport_delay.enabled || thrust_scale.enabled ||
           mass_error.enabled || ground_effect.enabled;
  }
};

// T_IGE / T_OGE at height z (m) for rotor radius r (m); 1 when r <= 0.
inline double ground_effect_ratio(double z_m, double r_m) {
  if (!(r_m > 0.0)) return 1.0;
  const double z = std::max(z_m, 0.5 * r_m);
  const double q = r_m / (4.0 * z);
  return 1.0 / (1.0 - q * q);
}

// Multiplier of every rotor force from thrust_scale and ground_effect at height z.
inline double rotor_force_factor(const ModelEffects& e, double z_m) {
  double f = 1.0;
  if (e.thrust_scale.enabled) f *= e.thrust_scale.scale;
  if (e.ground_effect.enabled) f *= ground_effect_ratio(z_m, e.ground_effect.rotor_radius_m);
  return f;
}

// True mass: the nominal one plus the payload of mass_error.
inline double true_mass(const ModelEffects& e, double nominal_kg) {
  return e.mass_error.enabled ? nominal_kg + e.mass_error.payload_kg : nominal_kg;
}

// Rotor drag acceleration in the body frame, -D R^T v (rotate it with R for the world frame).
inline Eigen::Vector3d rotor_drag_accel_body(const ModelEffects& e, const Eigen::Vector3d& v_body) {
  if (!e.rotor_drag.enabled) return Eigen::Vector3d::Zero();
  return -Eigen::Vector3d(e.rotor_drag.dx_per_s, e.rotor_drag.dy_per_s, e.rotor_drag.dz_per_s).cwiseProduct(v_body);
}

// Time constant of the rotor speed response heading from w to the command c.
inline double rotor_time_constant(const ModelEffects& e, double nominal_s, double c, double w) {
  if (!e.motor_lag.enabled) return nominal_s;
  return c >= w ? e.motor_lag.tau_up_s : e.motor_lag.tau_down_s;
}

inline double command_delay(const ModelEffects& e) {
  return e.transport_delay.enabled ? e.transport_delay.delay_s : 0.0;
}

// Checks bounds (positive time constants, radius, scale; a payload that leaves a positive mass).
[[nodiscard]] std::string validate_effects(const ModelEffects& e, double nominal_mass_kg);

}  // namespace flight::model
