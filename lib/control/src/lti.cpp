#include "flight/control/lti.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <unsupported/Eigen/MatrixFunctions>

namespace flight::control {

StateSpace c2d_zoh(const StateSpace& c, double period_s) {
  const Eigen::Index n = c.A.rows(), m = c.B.cols();
  if (c.A.cols() != n || c.B.rows() != n) throw std::invalid_argument("c2d_zoh: A must be n x n and B n x m");
  if (!(period_s > 0.0)) throw std::invalid_argument("c2d_zoh: period must be positive");
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = c.A * period_s;
  aug.topRightCorner(n, m) = c.B * period_s;
  const Eigen::MatrixXd e = aug.exp();
  StateSpace d{e.topLeftCorner(n, n), e.topRightCorner(n, m), c.C, c.D};
  return d;
}

StateSpace c2d_tustin(const StateSpace& c, double period_s) {
  const Eigen::Index n = c.A.rows();
  if (c.A.cols() != n || c.B.rows() != n) throw std::invalid_argument("c2d_tustin: A must be n x n and B n x m");
  if (!(period_s > 0.0)) throw std::invalid_argument("c2d_tustin: period must be positive");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd half = c.A * (period_s / 2.0);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(I - half);
  if (!lu.isInvertible()) throw std::invalid_argument("c2d_tustin: A has an eigenvalue at 2/T");
  const Eigen::MatrixXd inv = lu.inverse();
  const double rt = std::sqrt(period_s);
  StateSpace d;
  d.A = inv * (I + half);
  d.B = inv * c.B * rt;
  d.C = rt * c.C * inv;
  d.D = c.D + c.C * inv * c.B * (period_s / 2.0);
  return d;
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& m) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  return es.eigenvalues();
}

double spectral_radius(const Eigen::MatrixXd& m) {
  return eigenvalues(m).cwiseAbs().maxCoeff();
}

}  // namespace flight::control
