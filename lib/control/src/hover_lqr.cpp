#include "flight/control/hover_lqr.hpp"

#include <stdexcept>

#include "flight/control/dare.hpp"
#include "flight/control/lti.hpp"

namespace flight::control {

HoverLqr design_hover_lqr(const RigidBodyParams& body, const Eigen::MatrixXd& allocation, double period_s,
                          const HoverLqrSettings& s, double hover, double w_max) {
  constexpr int kNx = 12, kNi = 3;
  const StateSpace c = hover_model_12(body, allocation);
  StateSpace cont = c;
  const int n = s.integral ? kNx + kNi : kNx;
  if (s.integral) {
    cont.A = Eigen::MatrixXd::Zero(n, n);
    cont.A.topLeftCorner(kNx, kNx) = c.A;
    cont.A.block(kNx, 0, kNi, kNi).setIdentity();
    cont.B = Eigen::MatrixXd::Zero(n, c.B.cols());
    cont.B.topRows(kNx) = c.B;
    cont.C = Eigen::MatrixXd::Identity(n, n);
    cont.D = Eigen::MatrixXd::Zero(n, c.B.cols());
  }
  HoverLqr out;
  out.discrete = c2d_zoh(cont, period_s);
  Eigen::VectorXd alpha(n), xmax(n);
  const double ap = s.weight_position, az = s.weight_altitude, aa = s.weight_angle, ay = s.weight_yaw;
  const double av = s.weight_velocity, ar = s.weight_rate;
  alpha.head(kNx) << ap, ap, az, aa, aa, ay, av, av, av, ar, ar, ar;
  const double xp = s.max_position_m, xa = s.max_angle_rad, xv = s.max_velocity_mps, xr = s.max_rate_radps;
  xmax.head(kNx) << xp, xp, xp, xa, xa, xa, xv, xv, xv, xr, xr, xr;
  if (s.integral) {
    alpha.tail(kNi).setConstant(s.weight_integral);
    xmax.tail(kNi).setConstant(s.max_integral_m_s);
  }
  const Eigen::Index m = allocation.cols();
  const double umax = s.max_input > 0.0 ? s.max_input : w_max * w_max - hover * hover;
  if (!(umax > 0.0)) throw std::invalid_argument("no input headroom above hover");
  out.Q = bryson(alpha, xmax);
  out.R = bryson(Eigen::VectorXd::Constant(m, s.weight_input), Eigen::VectorXd::Constant(m, umax));
  const DareResult r = dare(out.discrete.A, out.discrete.B, out.Q, out.R);
  if (!r.error.empty()) throw std::invalid_argument("LQR design failed: " + r.error);
  out.K = r.K;
  out.K_wrench = allocation * r.K;
  out.closed_loop_poles = eigenvalues(out.discrete.A - out.discrete.B * r.K);
  out.residual = r.residual;
  out.iterations = r.iterations;
  return out;
}

}  // namespace flight::control
