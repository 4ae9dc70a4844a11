#pragma once
// Mean-square stability of a discrete Markov jump linear system
//   x(k+1) = A_{theta(k)} x(k),   Pr(theta(k+1) = j | theta(k) = i) = P(i, j),
// by the spectral radius of its second-moment operator: with Q_j(k) = E[x x' 1{theta(k) = j}],
// Q_j(k+1) = sum_i P(i, j) A_i Q_i(k) A_i', so that, vectorised, block (j, i) of the operator is
// P(i, j) A_i (x) A_i (Kronecker). The system is mean-square stable iff that radius is < 1
// (Costa, Fragoso, Marques, Discrete-Time Markov Jump Linear Systems, 2005, th. 3.9).
// When every row of P is the same distribution pi (independent modes, e.g. Bernoulli packet
// loss) the nonzero spectrum is that of sum_i pi_i A_i (x) A_i, n^2 instead of N n^2 wide. The
// operator is a positive map, so the radius is reached on symmetric matrices: it is computed
// there, on n (n + 1) / 2 coordinates per mode rather than n^2.
//
// Packet loss with hold-last-value. A plant x+ = A x + B u under u = -K x, where each sample's
// command (or, equivalently for a static state feedback, the state it is computed from) is lost
// with probability p and the actuator then holds the last command it got. With z = [x; u_prev]:
//   received (1 - p): x+ = (A - B K) x,  u_prev+ = -K x
//   lost     (p):     x+ = A x + B u_prev, u_prev+ = u_prev
// Design-time code: it allocates.
#include <array>
#include <vector>

#include <Eigen/Core>

namespace flight::control {

// Radius of the second-moment operator. Throws std::invalid_argument on mismatched sizes or a P
// that is not row-stochastic.
double mjls_second_moment_radius(const std::vector<Eigen::MatrixXd>& modes, const Eigen::MatrixXd& transition);

// The two modes above: [received, lost], with u_prev scaled by a constant that makes B and K of
// one size (a similarity: the radius does not change, its conditioning does).
std::array<Eigen::MatrixXd, 2> hold_last_value_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                                     const Eigen::MatrixXd& K);

// The radius of the hold-last-value loop when each sample is lost independently with probability p.
double hold_loss_radius(const std::array<Eigen::MatrixXd, 2>& modes, double p);

// The loss probability at which mean-square stability is lost (the radius crosses 1), by a scan
// (steps of 0.05, then 0.99) and bisection to `tolerance`. 0 if the loop is not stable without
// loss; 1 if it stays stable up to p = 0.99 (the lost mode alone is never asymptotically stable when A has
// an eigenvalue on the unit circle).
double hold_loss_threshold(const std::array<Eigen::MatrixXd, 2>& modes, double tolerance = 1e-4);

}  // namespace flight::control
