#include "flight/control/dare.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "flight/control/lti.hpp"

namespace flight::control {

DareResult dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                const Eigen::MatrixXd& R, int max_iterations, double tolerance) {
  DareResult r;
  const Eigen::Index n = A.rows(), m = B.cols();
  if (A.cols() != n || B.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m || R.cols() != m) {
    r.error = "dare: dimensions do not agree";
    return r;
  }
  Eigen::LLT<Eigen::MatrixXd> rllt(R);
  if (rllt.info() != Eigen::Success) {
    r.error = "dare: R must be positive definite";
    return r;
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  // SDA: A0 = A, G0 = B R^-1 B', H0 = Q;
  //   W = I + G H;  A+ = A W^-1 A;  G+ = G + A W^-1 G A';  H+ = H + A' H W^-1 A.
  // H converges to S.
  Eigen::MatrixXd Ak = A, G = B * rllt.solve(B.transpose()), H = 0.5 * (Q + Q.transpose());
  for (int k = 0; k < max_iterations; ++k) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(I + G * H);
    const Eigen::MatrixXd wa = lu.solve(Ak);          // W^-1 A
    const Eigen::MatrixXd wg = lu.solve(G);           // W^-1 G
    const Eigen::MatrixXd Hn = H + Ak.transpose() * H * wa;
    G = G + Ak * wg * Ak.transpose();
    Ak = Ak * wa;
    G = 0.5 * (G + G.transpose());
    const double change = (Hn - H).norm() / std::max(1.0, Hn.norm());
    H = 0.5 * (Hn + Hn.transpose());
    r.iterations = k + 1;
    if (!H.allFinite()) break;
    if (change < tolerance) break;
  }
  r.S = H;
  if (!r.S.allFinite()) {
    r.error = "dare: the iteration diverged (is (A, B) stabilisable and (A, Q) detectable?)";
    return r;
  }
  const Eigen::MatrixXd bsb = B.transpose() * r.S * B + R;
  r.K = bsb.ldlt().solve(B.transpose() * r.S * A);
  const Eigen::MatrixXd res = A.transpose() * r.S * A - r.S - (A.transpose() * r.S * B) * r.K + Q;
  r.residual = res.norm() / std::max(1.0, r.S.norm());
  if (!(r.residual < 1e-8)) r.error = "dare: residual too large (" + std::to_string(r.residual) + ")";
  else if (!(spectral_radius(A - B * r.K) < 1.0)) r.error = "dare: closed loop not stable";
  return r;
}

Eigen::MatrixXd bryson(const Eigen::VectorXd& weight, const Eigen::VectorXd& max_value) {
  if (weight.size() != max_value.size()) throw std::invalid_argument("bryson: sizes differ");
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(weight.size(), weight.size());
  for (Eigen::Index i = 0; i < weight.size(); ++i) {
    if (!(max_value[i] > 0.0) || !std::isfinite(max_value[i]))
      throw std::invalid_argument("bryson: maximum values must be positive and finite");
    if (!(weight[i] >= 0.0)) throw std::invalid_argument("bryson: weights must be >= 0");
    out(i, i) = weight[i] * weight[i] / (max_value[i] * max_value[i]);
  }
  return out;
}

}  // namespace flight::control
