#pragma once
// Seed 002's controller for the 2-DOF helicopter: the linearised plant (9)-(10) decoupled into a
// pitch and a yaw loop (eq. 12-16), each closed by the LPF-PID of eq. 19-20 (lpf_pid.hpp).
//
// Decoupling. With both columns of the linear model sharing their poles (G11 and G12 are
// b31/(s(s - a33)) and b32/(s(s - a33)), G21 and G22 likewise with a44), the decouplers of
// eq. 15-16 are constants: G_p = -G12/G11 = -b32/b31 and G_y = -G21/G22 = -b41/b42, and the motors
// get Vp = v_p + G_p v_y, Vy = G_y v_p + v_y, so that v_p moves only pitch and v_y only yaw
// (eq. 13-14). The decoupled plants are then (b31 + b32 G_y)/(s(s - a33)) for pitch and
// (b42 + b41 G_p)/(s(s - a44)) for yaw.
//
// Trim. The linearisation is about the voltages that hold pitch 0 against gravity; they are
// added to the controller's output (feed-forward), so the loops work on deviations as the linear
// design does. No allocation: update() and preset() are real-time safe.
#include <Eigen/Core>

#include "flight/control/lpf_pid.hpp"

namespace flight::control {

struct Heli2DofDecoupler {
  double gp = 0.0;  // Vp += gp * v_y  (eq. 15)
  double gy = 0.0;  // Vy += gy * v_p  (eq. 16)
};

// From B of (10) (rows pitch'' and yaw'', columns Vp and Vy).
Heli2DofDecoupler static_decoupler(const Eigen::Matrix2d& b_rates);

// Gains of the decoupled first-order-plus-integrator plants g/(s(s + a)) of each loop.
struct DecoupledAxis {
  double gain = 0.0;  // rad/s^2 per V
  double pole = 0.0;  // the non-integrator pole, 1/s (negative: stable)
};
struct DecoupledPlants {
  DecoupledAxis pitch, yaw;
};
// a33, a44 of (9) and B of (10) with the decoupler above.
DecoupledPlants decoupled_plants(double a33, double a44, const Eigen::Matrix2d& b_rates, const Heli2DofDecoupler& d);

// Our gains for Table I's helicopter (not the paper's, which are for its models (17)-(18)): each
// decoupled loop placed at (s + a)(s^2 + 2 0.8 w s + w^2), pitch w = 8, yaw w = 4 rad/s; no
// derivative kick (b = 0), integral clamped at 10 V, output at 24 V (the amplifier).
LpfPidGains heli2dof_table1_pitch_gains();
LpfPidGains heli2dof_table1_yaw_gains();

class Heli2DofLpfPid {
 public:
  Heli2DofLpfPid() = default;
  Heli2DofLpfPid(const LpfPidGains& pitch, const LpfPidGains& yaw, const Heli2DofDecoupler& d,
                 const Eigen::Vector2d& trim_v, double period_s);

  // References and measurements in rad; returns [Vp, Vy] (before the amplifiers' limits).
  Eigen::Vector2d update(double ref_pitch, double ref_yaw, double pitch, double yaw);

  // Bumpless: the next update with these arguments returns `applied` (given rates in rad/s).
  void preset(const Eigen::Vector2d& applied, double ref_pitch, double ref_yaw, double pitch, double yaw,
              double pitch_rate, double yaw_rate);
  void reset();

  [[nodiscard]] const Heli2DofDecoupler& decoupler() const { return d_; }

 private:
  LpfPid pitch_, yaw_;
  Heli2DofDecoupler d_;
  Eigen::Vector2d trim_ = Eigen::Vector2d::Zero();
};

}  // namespace flight::control
