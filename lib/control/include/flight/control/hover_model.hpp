#pragma once
// Hover linearisations of a multirotor in our frames (world ENU, body FLU, ZYX Euler angles).
//
// 12 states (seed 004 eq. 5-8), x = [p_x p_y p_z, roll pitch yaw, v_x v_y v_z, w_x w_y w_z]:
//   p' = v;  v_x' = g pitch, v_y' = -g roll, v_z' = dT / m;  (roll pitch yaw)' = w;  w' = J^-1 tau
// The paper's (6) has v_x' = -g theta, v_y' = g phi and its z down: positive pitch tilts our FLU
// thrust toward +x, positive roll toward -y, and our z is up, so only the signs differ.
// The input is whatever `wrench_per_input` maps to [dT, tau_x, tau_y, tau_z] (4 x m): the
// allocation matrix for squared rotor speeds (the paper's inputs Omega_i^2), or the identity for
// thrust and torques.
#include <Eigen/Core>
#include "flight/control/lti.hpp"

namespace flight::control {

struct RigidBodyParams {
  double mass_kg;
  double gravity_mps2;
  Eigen::Vector3d inertia_kgm2;
};

StateSpace hover_model_12(const RigidBodyParams& p, const Eigen::MatrixXd& wrench_per_input);

// Attitude only (seed 001 eq. 10-12, 16-17): x = [roll pitch yaw, w_x w_y w_z], y = angles,
// input through `torque_per_input` (3 x m): the identity for torques, or 2 L k_th w_bar ... for
// motor-speed deviations.
StateSpace attitude_model(const Eigen::Vector3d& inertia_kgm2, const Eigen::MatrixXd& torque_per_input);

// The extension with integral states on the outputs (seed 001 eq. 18-19): x_e = [x; x_int],
// A_e = [A 0; C 0], B_e = [B; 0]. (The paper integrates y - r; the reference enters separately.)
StateSpace with_integral_action(const StateSpace& s);

}  // namespace flight::control
