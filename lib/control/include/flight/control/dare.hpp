#pragma once
// Discrete algebraic Riccati equation and the discrete LQR gain (seed 004 eq. 10-12).
#include <string>
#include <Eigen/Core>

namespace flight::control {

struct DareResult {
  Eigen::MatrixXd S;        // stabilising solution
  Eigen::MatrixXd K;        // u = -K x: K = (B' S B + R)^-1 B' S A   (seed 004 eq. 11)
  double residual = 0.0;    // ||A'SA - S - A'SB (B'SB+R)^-1 B'SA + Q||_F / max(1, ||S||_F)
  int iterations = 0;
  std::string error;        // empty on success
};

// Solves A'SA - S - A'SB (B'SB + R)^-1 B'SA + Q = 0 (eq. 12) by the structure-preserving doubling
// algorithm (Chu, Fan, Lin 2005): quadratic convergence, no eigenvector computation, and it works
// for a singular A. Needs (A, B) stabilisable, (A, Q) detectable with no unobservable mode on the
// unit circle, Q = Q' >= 0, R = R' > 0. The result is checked (residual, closed loop stable) and
// error says what failed.
DareResult dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                const Eigen::MatrixXd& R, int max_iterations = 100, double tolerance = 1e-13);

// Bryson's rule (seed 004 eq. 13-14): diag(alpha_i^2 / max_i^2).
Eigen::MatrixXd bryson(const Eigen::VectorXd& weight, const Eigen::VectorXd& max_value);

}  // namespace flight::control
