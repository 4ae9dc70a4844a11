#pragma once
// The vehicle model file (deploy/models/*.yaml): one format read by the simulator, the controllers'
// design and the tools. Units are SI; frames are world ENU (z up) and body FLU (x forward, z up).
//
// Rotor layout "plus" (seed 001): rotor 1 on +x, 2 on +y, 3 on -x, 4 on -y. Rotors 1 and 3 spin so
// that their reaction torque is +z; 2 and 4 give -z. With F_i = k_th w_i^2 and tau_i = k_d w_i^2:
//   roll  torque = L k_th (w2^2 - w4^2)      pitch torque = L k_th (w3^2 - w1^2)
//   yaw   torque = k_d (w1^2 - w2^2 + w3^2 - w4^2)
// which is seed 001 eq. 3-5 with its NED axes turned into FLU (y and z flipped). Layout "x" puts
// rotor 1 front-right at 45 deg and counts counter-clockwise seen from above.
#include <array>
#include <string>
#include <Eigen/Core>
#include "flight/model/effects.hpp"
#include "flight/model/heli2dof.hpp"

namespace flight::model {

inline constexpr int kMaxRotors = 8;

enum class RotorLayout { plus, x };

// What flies: a multirotor (the fields below), or seed 002's 2-DOF helicopter on its stand
// (`kind: heli2dof` in the model file; VehicleModel::heli then holds it, and the multirotor
// fields keep their defaults except name, mass, gravity and rotor_count = 2 motors).
enum class VehicleKind { multirotor, heli2dof };

struct VehicleModel {
  std::string name = "quadrotor";
  double mass_kg = 0.996;
  double gravity_mps2 = 9.81;
  double arm_length_m = 0.225;
  Eigen::Vector3d inertia_kgm2{0.01073, 0.01073, 0.02135};  // principal, body axes
  double k_thrust = 1.32922e-5;    // N s^2 / rad^2
  double k_drag = 9.39741e-7;      // N m s^2 / rad^2
  double motor_time_constant_s = 0.02;
  double rotor_speed_min_radps = 0.0;
  double rotor_speed_max_radps = 900.0;
  int rotor_count = 4;
  RotorLayout layout = RotorLayout::plus;
  std::string description;
  // Physics beyond the nominal model, all off by default (effects.hpp). The simulator applies them;
  // the controllers' design reads the nominal part only.
  ModelEffects effects;
  VehicleKind kind = VehicleKind::multirotor;
  Heli2DofModel heli;  // kind == heli2dof only

  // Rotor speed that holds the vehicle still: w = sqrt(m g / (n k_th)) (seed 001 eq. 9).
  [[nodiscard]] double hover_rotor_speed() const;
  // Maps squared rotor speeds to [thrust N, torque x, y, z N m] (4 x n, n = rotor_count <= 8).
  [[nodiscard]] Eigen::Matrix<double, 4, Eigen::Dynamic> allocation() const;
};

// Reads a model file. Returns an empty string on success, otherwise what is wrong and where.
// Unknown keys are errors: a typo in a model file must not silently fly the defaults.
[[nodiscard]] std::string load_vehicle_model(const std::string& path, VehicleModel& out);
[[nodiscard]] std::string parse_vehicle_model(const std::string& yaml_text, VehicleModel& out);
// The model as a model file (every key, effects included) that parse_vehicle_model reads back.
[[nodiscard]] std::string format_vehicle_model(const VehicleModel& m);
// Reads either kind of model file (`kind: heli2dof` or none): for the processes that fly both,
// flightd and flight-plugin-vet. load_vehicle_model stays multirotor-only, so that a tool that
// cannot fly a helicopter refuses its file.
[[nodiscard]] std::string load_any_vehicle_model(const std::string& path, VehicleModel& out);
// The model-file kind of a file: "heli2dof", "multirotor" (no `kind:` key), or "" if unreadable.
[[nodiscard]] std::string model_file_kind(const std::string& path);
// Checks physical plausibility (positive mass, inertia, coefficients, speed limits that can hover).
[[nodiscard]] std::string validate(const VehicleModel& m);

}  // namespace flight::model
