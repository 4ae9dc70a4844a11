#include "flight/control/hover_model.hpp"

#include <stdexcept>

namespace flight::control {

StateSpace hover_model_12(const RigidBodyParams& p, const Eigen::MatrixXd& w) {
  if (w.rows() != 4 || w.cols() < 1) throw std::invalid_argument("hover_model_12: wrench_per_input must be 4 x m");
  const Eigen::Index m = w.cols();
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(12, 12);
  s.A.block<3, 3>(0, 6).setIdentity();
  s.A.block<3, 3>(3, 9).setIdentity();
  s.A(6, 4) = p.gravity_mps2;
  s.A(7, 3) = -p.gravity_mps2;
  s.B = Eigen::MatrixXd::Zero(12, m);
  s.B.row(8) = w.row(0) / p.mass_kg;
  for (int i = 0; i < 3; ++i) s.B.row(9 + i) = w.row(1 + i) / p.inertia_kgm2[i];
  s.C = Eigen::MatrixXd::Identity(12, 12);
  s.D = Eigen::MatrixXd::Zero(12, m);
  return s;
}

StateSpace attitude_model(const Eigen::Vector3d& j, const Eigen::MatrixXd& t) {
  if (t.rows() != 3 || t.cols() < 1) throw std::invalid_argument("attitude_model: torque_per_input must be 3 x m");
  StateSpace s;
  s.A = Eigen::MatrixXd::Zero(6, 6);
  s.A.topRightCorner(3, 3).setIdentity();
  s.B = Eigen::MatrixXd::Zero(6, t.cols());
  for (int i = 0; i < 3; ++i) s.B.row(3 + i) = t.row(i) / j[i];
  s.C = Eigen::MatrixXd::Zero(3, 6);
  s.C.leftCols(3).setIdentity();
  s.D = Eigen::MatrixXd::Zero(3, t.cols());
  return s;
}

StateSpace with_integral_action(const StateSpace& s) {
  const Eigen::Index n = s.A.rows(), m = s.B.cols(), p = s.C.rows();
  StateSpace e;
  e.A = Eigen::MatrixXd::Zero(n + p, n + p);
  e.A.topLeftCorner(n, n) = s.A;
  e.A.bottomLeftCorner(p, n) = s.C;
  e.B = Eigen::MatrixXd::Zero(n + p, m);
  e.B.topRows(n) = s.B;
  e.C = Eigen::MatrixXd::Zero(p, n + p);
  e.C.leftCols(n) = s.C;
  e.D = Eigen::MatrixXd::Zero(p, m);
  return e;
}

}  // namespace flight::control
