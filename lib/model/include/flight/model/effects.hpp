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

// Airframe drag quadratic in the airspeed, seed 000 eq. 8, D = 1/2 C_D rho v^2 S, taken per body
// axis: F_i = -1/2 rho (C_D S)_i |v_i| v_i with v the body-frame airspeed. The products C_D S are the
// parameters (m^2): the paper's S_s (side) acts on x and y, S_t (top) on z. rho is the air density.
struct QuadraticDrag {
  bool enabled = false;
  double cd_area_x_m2 = 0.0, cd_area_y_m2 = 0.0, cd_area_z_m2 = 0.0;
  double air_density_kgpm3 = 1.225;
};

// The centre of gravity sits at (x_m, y_m) in the body frame from the point the rotor positions are
// measured from, so the thrust T along body z makes an extra torque -r x (T e_z) = (-y T, x T, 0).
// A height offset (z) makes no torque with the thrust along body z and is left out.
struct CogOffset {
  bool enabled = false;
  double x_m = 0.0, y_m = 0.0;
};

// The battery's voltage falls with the charge drawn, and with it the rotor speed each command
// reaches: the command-to-speed gain is 1 - loss_per_ah * q, q the charge drawn since the recording
// began (Ah). The current is estimated from the shaft power the rotors take, sum k_d |w|^3, as
// I = P / (efficiency * pack_voltage_v); efficiency and voltage only set the unit of q (they are not
// fitted: only their ratio to loss_per_ah shows in a flight).
struct BatterySag {
  bool enabled = false;
  double loss_per_ah = 0.0;
  double pack_voltage_v = 11.1;
  double efficiency = 0.7;
};

// Rotor inertia J_r (kg m^2, each rotor about its axis). Rotor i of spin sign s_i (the sign of its
// drag torque on the body) carries angular momentum -s_i J_r w_i e_z, which adds to the body torque
//   the reaction to its acceleration  J_r sum(s_i w_i') e_z, and
//   the gyroscopic torque             J_r W (w_y, -w_x, 0),  W = sum(s_i w_i).
struct RotorGyro {
  bool enabled = false;
  double rotor_inertia_kgm2 = 0.0;
};

// The air moves at (vx, vy, vz) m/s in the world frame, plus gusts: per axis a first-order
// Gauss-Markov process of standard deviation gust_mps and correlation time gust_time_s (seeded, so a
// flight can be repeated). Wind acts through the airframe's drag only: rotor_drag and quadratic_drag
// see the airspeed v - v_wind, so it needs one of them enabled.
struct Wind {
  bool enabled = false;
  double vx_mps = 0.0, vy_mps = 0.0, vz_mps = 0.0;
  double gust_mps = 0.0, gust_time_s = 1.0;
  int seed = 1;
};

// One motor (motor, counted from 1) reaches gain times the speed it is commanded (a worn bearing, a
// weak ESC or a damaged propeller hub): its steady speed is gain * c.
struct WeakMotor {
  bool enabled = false;
  int motor = 1;
  double gain = 1.0;
};

struct ModelEffects {
  RotorDrag rotor_drag;
  MotorLag motor_lag;
  TransportDelay transport_delay;
  ThrustScale thrust_scale;
  MassError mass_error;
  GroundEffect ground_effect;
  QuadraticDrag quadratic_drag;
  CogOffset cog_offset;
  BatterySag battery_sag;
  RotorGyro rotor_gyro;
  Wind wind;
  WeakMotor weak_motor;

  [[nodiscard]] bool any() const {
    return rotor_drag.enabled || motor_lag.enabled || transport_delay.enabled || thrust_scale.enabled ||
           mass_error.enabled || ground_effect.enabled || quadratic_drag.enabled || cog_offset.enabled ||
           battery_sag.enabled || rotor_gyro.enabled || wind.enabled || weak_motor.enabled;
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

// Drag acceleration in the body frame from both drag effects, for the body airspeed (body velocity
// minus the wind in the body frame) and the true mass.
inline Eigen::Vector3d drag_accel_body(const ModelEffects& e, const Eigen::Vector3d& air_body, double mass_kg) {
  Eigen::Vector3d a = rotor_drag_accel_body(e, air_body);
  if (e.quadratic_drag.enabled) {
    const auto& q = e.quadratic_drag;
    const Eigen::Vector3d cda(q.cd_area_x_m2, q.cd_area_y_m2, q.cd_area_z_m2);
    a -= (0.5 * q.air_density_kgpm3 / mass_kg) * cda.cwiseProduct(air_body.cwiseAbs().cwiseProduct(air_body));
  }
  return a;
}

// Mean wind in the world frame (zero when off); the gusts come on top in the simulator.
inline Eigen::Vector3d mean_wind(const ModelEffects& e) {
  if (!e.wind.enabled) return Eigen::Vector3d::Zero();
  return {e.wind.vx_mps, e.wind.vy_mps, e.wind.vz_mps};
}

// Extra body torque of the centre-of-gravity offset for an (effective) collective thrust T.
inline Eigen::Vector3d cog_offset_torque(const ModelEffects& e, double thrust_n) {
  if (!e.cog_offset.enabled) return Eigen::Vector3d::Zero();
  return {-e.cog_offset.y_m * thrust_n, e.cog_offset.x_m * thrust_n, 0.0};
}

// Extra body torque of the rotors' inertia: W = sum(s_i w_i) and its rate dW.
inline Eigen::Vector3d rotor_gyro_torque(const ModelEffects& e, const Eigen::Vector3d& omega, double w_sum,
                                         double w_sum_rate) {
  if (!e.rotor_gyro.enabled) return Eigen::Vector3d::Zero();
  const double jr = e.rotor_gyro.rotor_inertia_kgm2;
  return jr * Eigen::Vector3d(w_sum * omega.y(), -w_sum * omega.x(), w_sum_rate);
}

// Charge drawn per second (Ah/s) by rotors at speeds w (n of them) with drag coefficient k_d.
inline double battery_current_ah_per_s(const ModelEffects& e, double k_drag, const double* w, int n) {
  if (!e.battery_sag.enabled) return 0.0;
  double p = 0.0;
  for (int i = 0; i < n; ++i) p += k_drag * std::abs(w[i] * w[i] * w[i]);
  return p / (e.battery_sag.efficiency * e.battery_sag.pack_voltage_v) / 3600.0;
}

// Command-to-speed gain of rotor i (from 0) after charge q_ah has been drawn.
inline double command_gain(const ModelEffects& e, int rotor, double q_ah) {
  double g = 1.0;
  if (e.battery_sag.enabled) g *= std::max(0.0, 1.0 - e.battery_sag.loss_per_ah * q_ah);
  if (e.weak_motor.enabled && rotor == e.weak_motor.motor - 1) g *= e.weak_motor.gain;
  return g;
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
[[nodiscard]] std::string validate_effects(const ModelEffects& e, double nominal_mass_kg, int rotor_count = 4);

}  // namespace flight::model
