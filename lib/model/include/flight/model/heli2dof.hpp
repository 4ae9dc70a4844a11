#pragma once
// The 2-DOF helicopter of seed 002 (Mohammed, Mary; a Quanser-type bench): a body on a pivot that
// pitches and yaws, driven by a pitch (front) and a yaw (tail) rotor through motor voltages.
//
//   (Jp + m l^2) pitch'' = Kp1 Vp + Kp2 Vy - Bp pitch' + zeta                              (1)
//   (Jy + m l^2 cos^2 pitch) yaw'' = Ky1 Vp + Ky2 Vy - By yaw' + aleph                     (2)
//   zeta  = -m l^2 sin(pitch) cos(pitch) yaw'^2 - m g l cos(pitch)                         (3)
//   aleph = 2 m l^2 sin(pitch) cos(pitch) pitch' yaw'                                      (4)
//
// Names. The paper's prose calls pitch psi and yaw theta while its equations (1)-(4) use theta
// for pitch (it multiplies Jp and sits inside the cos^2 of the yaw inertia) and its state (7)
// lists psi first with the pitch damping Bp; the code says pitch and yaw and keeps the state order
// of (7): x = [pitch, yaw, pitch', yaw'], u = [Vp, Vy].
//
// (1)-(4) are the Euler-Lagrange equations of T = 1/2 (Jp + m l^2) pitch'^2 + 1/2 (Jy + m l^2
// cos^2 pitch) yaw'^2 and V = m g l sin(pitch): with no input and no damping T + V is constant,
// which the unit tests use. Table I gives B as "N/V"; as damping torques they are N m s/rad.
// Pitch 0 is the horizontal body; gravity then pulls hardest (m g l), so hovering there needs
// the trim voltages below.
#include <array>
#include <string>

#include <Eigen/Core>

namespace flight::model {

struct Heli2DofModel {
  std::string name = "heli2dof";
  std::string description;
  double kp1_nm_per_v = 0.204;  // pitch torque from the pitch motor (Table I)
  double kp2_nm_per_v = 0.006;  // pitch torque from the yaw motor
  double ky1_nm_per_v = 0.021;  // yaw torque from the pitch motor
  double ky2_nm_per_v = 0.072;  // yaw torque from the yaw motor
  double bp_nms = 0.800;        // viscous damping about pitch
  double by_nms = 0.318;        // viscous damping about yaw
  double jp_kgm2 = 0.038;
  double jy_kgm2 = 0.043;
  double mass_kg = 1.387;
  double arm_m = 0.186;         // l: pivot to centre of mass
  double gravity_mps2 = 9.81;
  // Not in the paper (ours): the amplifiers' limits and the pitch stops of the bench.
  std::array<double, 2> voltage_max_v{24.0, 24.0};
  std::array<double, 2> pitch_limits_rad{-0.7, 0.7};

  [[nodiscard]] double pitch_inertia() const { return jp_kgm2 + mass_kg * arm_m * arm_m; }
  [[nodiscard]] double yaw_inertia(double pitch) const;
};

using Heli2DofState = Eigen::Vector4d;  // [pitch, yaw, pitch', yaw'], rad and rad/s
using Heli2DofInput = Eigen::Vector2d;  // [Vp, Vy], V

// Right-hand side of (1)-(4); `disturbance_nm` adds torques about pitch and yaw (the robustness
// study's pulse disturbance enters here).
[[nodiscard]] Heli2DofState heli2dof_derivative(const Heli2DofModel& m, const Heli2DofState& x, const Heli2DofInput& u,
                                                const Eigen::Vector2d& disturbance_nm = Eigen::Vector2d::Zero());

// Kinetic plus potential energy (zero at pitch 0), J.
[[nodiscard]] double heli2dof_energy(const Heli2DofModel& m, const Heli2DofState& x);

// Linearisation about rest at pitch `pitch0` (any yaw): x' = A (x - x0) + B (u - u0), with u0 the
// trim voltages that hold pitch0 with no yaw torque. At pitch0 = 0 this is the paper's (9)-(10).
struct Heli2DofLinear {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
  Eigen::Matrix<double, 2, 4> C;  // (11): pitch and yaw measured
  Heli2DofInput trim_v;
};
[[nodiscard]] Heli2DofLinear linearise_heli2dof(const Heli2DofModel& m, double pitch0 = 0.0);

// The voltages that hold pitch0 at rest with zero yaw torque (solves the 2 x 2 torque map).
[[nodiscard]] Heli2DofInput heli2dof_trim(const Heli2DofModel& m, double pitch0);

// The simulator's plant: RK4 with the voltages clipped to the amplifiers' limits and the pitch
// held inside its stops (an inelastic stop: the pitch rate into a stop is cancelled).
class Heli2DofPlant {
 public:
  explicit Heli2DofPlant(const Heli2DofModel& m) : m_(m) {}
  void step(double dt, const Heli2DofInput& volts, const Eigen::Vector2d& disturbance_nm = Eigen::Vector2d::Zero());
  Heli2DofState& state() { return x_; }
  [[nodiscard]] const Heli2DofState& state() const { return x_; }
  [[nodiscard]] const Heli2DofModel& model() const { return m_; }
  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] Heli2DofInput applied() const { return applied_; }
  [[nodiscard]] bool at_stop() const { return at_stop_; }

 private:
  Heli2DofModel m_;
  Heli2DofState x_ = Heli2DofState::Zero();
  Heli2DofInput applied_ = Heli2DofInput::Zero();
  double t_ = 0.0;
  bool at_stop_ = false;
};

// Model files (deploy/models/heli2dof.yaml): `kind: heli2dof` and the keys of Heli2DofModel,
// each optional (Table I by default); unknown keys are errors. Returns "" or what is wrong.
[[nodiscard]] std::string parse_heli2dof_model(const std::string& yaml_text, Heli2DofModel& out);
[[nodiscard]] std::string load_heli2dof_model(const std::string& path, Heli2DofModel& out);
[[nodiscard]] std::string validate(const Heli2DofModel& m);

}  // namespace flight::model
