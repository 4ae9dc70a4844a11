#pragma once
// Pole placement for multi-input systems, and the reduced-order observer built on it.
#include <complex>
#include <string>
#include <vector>
#include <Eigen/Core>

namespace flight::control {

using Poles = std::vector<std::complex<double>>;

struct PlaceResult {
  Eigen::MatrixXd K;        // A - B K has the requested poles
  double condition = 0.0;   // of the eigenvector matrix X: large means the poles are fragile
  std::string error;
};

// Multi-input pole placement by the Sylvester-equation method (Bhattacharyya and de Souza 1982):
// pick G (m x n), solve A X - X L = B G with L real block-diagonal holding the poles, K = G X^-1.
// Unlike Ackermann's formula it needs no single-input cyclic reduction and works when B has rank
// below its column count (seed 001: four motors, rank-3 B). Several deterministic G are tried and
// the best-conditioned X kept. Complex poles must come in adjacent conjugate pairs; a pole may not
// be an eigenvalue of A. The poles of the result are checked.
PlaceResult place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Poles& poles);

// Reduced-order (Luenberger/Gopinath) observer for x = [y; x2], y = x(0:p) measured:
//   z' = F z + Gy y + Gu u,   x2_hat = z + L y,   F = A22 - L A12 with the given poles.
// The paper's form (seed 001 eq. 21) writes the gain as L_obs with eig(A22 + L_obs A12): L_obs = -L.
struct ReducedObserver {
  Eigen::MatrixXd F, Gy, Gu, L;
  std::string error;
};
ReducedObserver reduced_order_observer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, Eigen::Index measured,
                                       const Poles& poles);

}  // namespace flight::control
