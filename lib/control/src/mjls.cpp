#include "flight/control/mjls.hpp"

#include <cmath>
#include <stdexcept>

#include "flight/control/lti.hpp"

namespace flight::control {

namespace {

// The map Z -> A Z A' on symmetric n x n matrices, in the coordinates of vech (the upper
// triangle, row by row): n (n + 1) / 2 wide instead of the n^2 of A (x) A. The second-moment
// operator is a positive map, so its spectral radius has a positive semidefinite eigenvector
// (Krein-Rutman) and the symmetric part alone gives the radius.
Eigen::MatrixXd congruence_on_symmetric(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows(), m = n * (n + 1) / 2;
  Eigen::MatrixXd op(m, m);
  Eigen::Index col = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j, ++col) {
      // Basis element e_i e_j' + e_j e_i' (e_i e_i' on the diagonal).
      Eigen::MatrixXd img = a.col(i) * a.col(j).transpose();
      if (i != j) img += a.col(j) * a.col(i).transpose();
      Eigen::Index row = 0;
      for (Eigen::Index r = 0; r < n; ++r)
        for (Eigen::Index c = r; c < n; ++c) op(row++, col) = img(r, c);
    }
  }
  return op;
}

// Diagonal similarity that evens out the row and column norms (Parlett and Reinsch's balancing,
// powers of 2 so that it is exact): the operator of a loop whose states have very different
// units (rad against squared rotor speeds) is otherwise too ill-conditioned for the eigenvalue
// solver, which then returns radii in the thousands for a stable loop.
void balance(Eigen::MatrixXd& m) {
  const Eigen::Index n = m.rows();
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = m.col(i).cwiseAbs().sum() - std::abs(m(i, i)), r = m.row(i).cwiseAbs().sum() - std::abs(m(i, i));
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0;
      const double s = c + r;
      double cc = c, rr = r;
      while (cc < rr / 2.0) cc *= 2.0, rr /= 2.0, f *= 2.0;
      while (cc >= rr * 2.0) cc /= 2.0, rr *= 2.0, f /= 2.0;
      if ((cc + rr) < 0.95 * s) {
        changed = true;
        m.row(i) /= f;
        m.col(i) *= f;
      }
    }
  }
}

double radius(Eigen::MatrixXd op) {
  balance(op);
  return spectral_radius(op);
}

}  // namespace

double mjls_second_moment_radius(const std::vector<Eigen::MatrixXd>& modes, const Eigen::MatrixXd& P) {
  const auto N = static_cast<Eigen::Index>(modes.size());
  if (N == 0 || P.rows() != N || P.cols() != N) throw std::invalid_argument("mjls: one row and column of P per mode");
  const Eigen::Index n = modes[0].rows();
  for (const auto& a : modes)
    if (a.rows() != n || a.cols() != n) throw std::invalid_argument("mjls: modes must be square and of one size");
  for (Eigen::Index i = 0; i < N; ++i) {
    if ((P.row(i).array() < 0.0).any() || std::abs(P.row(i).sum() - 1.0) > 1e-9)
      throw std::invalid_argument("mjls: P must be row-stochastic");
  }
  bool independent = true;
  for (Eigen::Index i = 1; i < N; ++i) independent = independent && (P.row(i) - P.row(0)).cwiseAbs().maxCoeff() < 1e-15;
  if (independent) {
    Eigen::MatrixXd op = Eigen::MatrixXd::Zero(n * (n + 1) / 2, n * (n + 1) / 2);
    for (Eigen::Index i = 0; i < N; ++i)
      if (P(0, i) > 0.0) op += P(0, i) * congruence_on_symmetric(modes[static_cast<size_t>(i)]);
    return radius(op);
  }
  const Eigen::Index m = n * (n + 1) / 2;
  Eigen::MatrixXd op = Eigen::MatrixXd::Zero(N * m, N * m);
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::MatrixXd k = congruence_on_symmetric(modes[static_cast<size_t>(i)]);
    for (Eigen::Index j = 0; j < N; ++j)
      if (P(i, j) > 0.0) op.block(j * m, i * m, m, m) = P(i, j) * k;
  }
  return radius(op);
}

std::array<Eigen::MatrixXd, 2> hold_last_value_modes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                                     const Eigen::MatrixXd& K) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || K.rows() != m || K.cols() != n)
    throw std::invalid_argument("hold_last_value_modes: A n x n, B n x m, K m x n");
  // u_prev is kept in units of sigma (a similarity, so the spectra do not change) that make B and
  // K the same size: the command's units (squared rotor speeds) are otherwise 1e5 times the state's.
  const double nb = B.norm(), nk = K.norm();
  const double sigma = nb > 0.0 && nk > 0.0 ? std::sqrt(nk / nb) : 1.0;
  Eigen::MatrixXd received = Eigen::MatrixXd::Zero(n + m, n + m), lost = received;
  received.topLeftCorner(n, n) = A - B * K;
  received.bottomLeftCorner(m, n) = -K / sigma;
  lost.topLeftCorner(n, n) = A;
  lost.topRightCorner(n, m) = B * sigma;
  lost.bottomRightCorner(m, m) = Eigen::MatrixXd::Identity(m, m);
  return {received, lost};
}

double hold_loss_radius(const std::array<Eigen::MatrixXd, 2>& modes, double p) {
  Eigen::MatrixXd P(2, 2);
  P << 1.0 - p, p, 1.0 - p, p;
  return mjls_second_moment_radius({modes[0], modes[1]}, P);
}

double hold_loss_threshold(const std::array<Eigen::MatrixXd, 2>& modes, double tolerance) {
  if (hold_loss_radius(modes, 0.0) >= 1.0) return 0.0;
  double lo = 0.0, hi = -1.0;
  for (int i = 1; i <= 20; ++i) {
    const double p = i < 20 ? 0.05 * i : 0.99;
    if (hold_loss_radius(modes, p) >= 1.0) {
      hi = p;
      break;
    }
    lo = p;
  }
  if (hi < 0.0) return 1.0;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    (hold_loss_radius(modes, mid) >= 1.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace flight::control
