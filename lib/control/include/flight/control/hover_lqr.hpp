#pragma once
// Seed 004's LQR design about hover (eq. 5-14), shared by the lqr plugin and the papers tests.
#include <string>
#include <Eigen/Core>
#include "flight/control/hover_model.hpp"

namespace flight::control {

// Bryson's rule settings (eq. 13-14). Defaults: the paper's choices, alpha = 0 on the velocities
// and rates, the largest alpha on the angles; the maxima are ours (the paper prints none).
struct HoverLqrSettings {
  double max_position_m = 1.0, max_angle_rad = 1.0, max_velocity_mps = 1.0, max_rate_radps = 1.0;
  double weight_position = 1.0, weight_altitude = 1.0, weight_angle = 2.0, weight_yaw = 2.0;
  double weight_velocity = 0.0, weight_rate = 0.0;
  double max_input = 0.0;  // per input; 0: w_max^2 - w_hover^2 (the squared-speed headroom)
  double weight_input = 1.0;
  bool integral = false;   // three more states: integrals of the position error
  double max_integral_m_s = 0.5, weight_integral = 0.5;
};

struct HoverLqr {
  StateSpace discrete;                // ZOH at the period, 12 (or 15) states
  Eigen::MatrixXd Q, R;               // Bryson
  Eigen::MatrixXd K;                  // over the model's inputs (squared rotor speeds): u = -K x
  Eigen::MatrixXd K_wrench;           // allocation * K: [dT, tau] = -K_wrench x
  Eigen::VectorXcd closed_loop_poles; // eig(Ad - Bd K)
  double residual = 0.0;
  int iterations = 0;
};

// Throws std::invalid_argument on bad settings or when the DARE fails its checks.
// `allocation` maps squared rotor speeds to [T, tau] (4 x n); `max_rotor_speed` and `hover_speed`
// give the default input maximum.
HoverLqr design_hover_lqr(const RigidBodyParams& body, const Eigen::MatrixXd& allocation, double period_s,
                          const HoverLqrSettings& s, double hover_speed_radps, double max_rotor_speed_radps);

}  // namespace flight::control
