#pragma once
// Seed 001's attitude controller (eq. 16-21): state feedback with integral action on roll, pitch,
// yaw by pole placement, a reduced-order observer for the three angular rates, both in continuous
// time from the hover linearisation, then Tustin at the loop period. Shared by the
// state_feedback_observer plugin and the papers tests.
#include <string>
#include <Eigen/Core>
#include "flight/control/lti.hpp"
#include "flight/control/place.hpp"

namespace flight::control {

struct AttitudeObserverDesign {
  StateSpace plant;          // x = [angles, rates], u = body torques (eq. 16-17 with torque inputs)
  StateSpace extended;       // with the three integral states (eq. 18-19)
  Eigen::MatrixXd K;         // u = -K x_e; the paper's F_e = -K (eq. 20)
  ReducedObserver observer;  // continuous, eq. 21 (the paper's L_obs = -observer.L)
  // Tustin of the observer seen as a system from w = [y; u] to the rate estimate:
  //   zeta+ = Ad zeta + Bd w,   rates_hat = Cd zeta + Dd w
  StateSpace observer_discrete;
  Eigen::VectorXcd closed_loop_poles;  // eig(A_e - B_e K)
  Eigen::VectorXcd observer_poles;     // eig(F)
};

// Throws std::invalid_argument when the poles cannot be placed. The torques may be mapped to any
// actuator afterwards: the closed-loop poles depend only on A and the range of B.
AttitudeObserverDesign design_attitude_observer(const Eigen::Vector3d& inertia_kgm2, const Poles& feedback_poles,
                                                const Poles& observer_poles, double period_s);

}  // namespace flight::control
