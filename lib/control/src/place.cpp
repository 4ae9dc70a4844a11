#include "flight/control/place.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace flight::control {

namespace {

// Real block-diagonal matrix with the poles as eigenvalues ([a b; -b a] for a +- bi).
bool pole_matrix(const Poles& poles, Eigen::MatrixXd& L, std::string& error) {
  const auto n = static_cast<Eigen::Index>(poles.size());
  L = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto p = poles[static_cast<size_t>(i)];
    if (std::abs(p.imag()) < 1e-12) {
      L(i, i) = p.real();
      continue;
    }
    if (i + 1 >= n || std::abs(poles[static_cast<size_t>(i + 1)] - std::conj(p)) > 1e-9 * std::max(1.0, std::abs(p))) {
      error = "place: complex poles must come in adjacent conjugate pairs";
      return false;
    }
    L(i, i) = L(i + 1, i + 1) = p.real();
    L(i, i + 1) = std::abs(p.imag());
    L(i + 1, i) = -std::abs(p.imag());
    ++i;
  }
  return true;
}

// Largest distance from a requested pole to the nearest eigenvalue of m (each matched once).
double pole_error(const Eigen::MatrixXd& m, const Poles& poles) {
  Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues();
  std::vector<bool> used(static_cast<size_t>(ev.size()), false);
  double worst = 0.0;
  for (const auto& p : poles) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index bi = 0;
    for (Eigen::Index j = 0; j < ev.size(); ++j)
      if (!used[static_cast<size_t>(j)] && std::abs(ev[j] - p) < best) best = std::abs(ev[j] - p), bi = j;
    used[static_cast<size_t>(bi)] = true;
    worst = std::max(worst, best / std::max(1.0, std::abs(p)));
  }
  return worst;
}

}  // namespace

PlaceResult place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Poles& poles) {
  PlaceResult r;
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || static_cast<Eigen::Index>(poles.size()) != n) {
    r.error = "place: A must be n x n, B n x m, and there must be n poles";
    return r;
  }
  Eigen::MatrixXd L;
  if (!pole_matrix(poles, L, r.error)) return r;
  const Eigen::MatrixXd In = Eigen::MatrixXd::Identity(n, n);
  // vec(A X - X L) = (I (x) A - L' (x) I) vec(X)
  Eigen::MatrixXd sylv = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      sylv.block(j * n, i * n, n, n) = -L(i, j) * In;
      if (i == j) sylv.block(j * n, i * n, n, n) += A;
    }
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(sylv);
  if (std::abs(lu.determinant()) == 0.0 || !std::isfinite(lu.rcond()) || lu.rcond() < 1e-14) {
    r.error = "place: a requested pole is an eigenvalue of A";
    return r;
  }
  std::mt19937 rng(12345u);  // fixed: the same params always give the same gains
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  double best_cond = std::numeric_limits<double>::infinity();
  for (int attempt = 0; attempt < 40; ++attempt) {
    Eigen::MatrixXd G(m, n);
    for (Eigen::Index i = 0; i < G.size(); ++i) G.data()[i] = uni(rng);
    const Eigen::MatrixXd rhs = B * G;
    const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), n * n));
    const Eigen::MatrixXd X = Eigen::Map<const Eigen::MatrixXd>(x.data(), n, n);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(X);
    const auto& sv = svd.singularValues();
    if (!(sv(n - 1) > 0.0)) continue;
    const double cond = sv(0) / sv(n - 1);
    if (!std::isfinite(cond) || cond > 1e12 || cond >= best_cond) continue;
    const Eigen::MatrixXd K = G * X.inverse();
    if (pole_error(A - B * K, poles) > 1e-6) continue;
    best_cond = cond;
    r.K = K;
    r.condition = cond;
  }
  if (r.K.size() == 0) r.error = "place: no gain found (is (A, B) controllable?)";
  return r;
}

ReducedObserver reduced_order_observer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Index p,
                                       const Poles& poles) {
  ReducedObserver o;
  const Eigen::Index n = A.rows(), q = n - p;
  if (p <= 0 || q <= 0 || A.cols() != n || B.rows() != n || static_cast<Eigen::Index>(poles.size()) != q) {
    o.error = "reduced_order_observer: need 0 < measured < n and n - measured poles";
    return o;
  }
  const Eigen::MatrixXd A11 = A.topLeftCorner(p, p), A12 = A.topRightCorner(p, q);
  const Eigen::MatrixXd A21 = A.bottomLeftCorner(q, p), A22 = A.bottomRightCorner(q, q);
  const Eigen::MatrixXd B1 = B.topRows(p), B2 = B.bottomRows(q);
  // Duality: eig(A22 - L A12) = eig(A22' - A12' L').
  const PlaceResult dual = place(A22.transpose(), A12.transpose(), poles);
  if (!dual.error.empty()) {
    o.error = "reduced_order_observer: " + dual.error;
    return o;
  }
  o.L = dual.K.transpose();
  o.F = A22 - o.L * A12;
  o.Gy = o.F * o.L + A21 - o.L * A11;
  o.Gu = B2 - o.L * B1;
  return o;
}

}  // namespace flight::control
