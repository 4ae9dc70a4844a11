#pragma once
// Design-time linear systems: continuous/discrete state space, c2d by zero-order hold and by Tustin.
// These run in create() (they allocate); the plugins copy the result into fixed-size matrices.
#include <Eigen/Core>

namespace flight::control {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
};

// Zero-order hold: exp([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]] (Van Loan's augmented matrix, so
// that a singular A, e.g. a chain of integrators, needs no inverse). C and D are unchanged.
StateSpace c2d_zoh(const StateSpace& c, double period_s);

// Tustin (bilinear, s = 2/T (z - 1)/(z + 1)) in the balanced realisation
//   Ad = (I - A T/2)^-1 (I + A T/2),  Bd = (I - A T/2)^-1 B sqrt(T),
//   Cd = sqrt(T) C (I - A T/2)^-1,    Dd = D + C (I - A T/2)^-1 B T/2,
// which keeps the transfer function exactly C(s) at s = 2/T (z-1)/(z+1). Throws
// std::invalid_argument when A has an eigenvalue at 2/T (I - A T/2 singular).
StateSpace c2d_tustin(const StateSpace& c, double period_s);

// Eigenvalues of a real square matrix, as complex numbers.
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& m);
// Largest |eigenvalue| (discrete-time stability: < 1).
double spectral_radius(const Eigen::MatrixXd& m);

}  // namespace flight::control
