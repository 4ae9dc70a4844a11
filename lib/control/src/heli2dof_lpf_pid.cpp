#include "flight/control/heli2dof_lpf_pid.hpp"

#include <cmath>
#include <stdexcept>

namespace flight::control {

Heli2DofDecoupler static_decoupler(const Eigen::Matrix2d& b) {
  if (!(std::abs(b(0, 0)) > 0.0) || !(std::abs(b(1, 1)) > 0.0))
    throw std::invalid_argument("decoupling needs each motor to act on its own axis (b31, b42 != 0)");
  return {-b(0, 1) / b(0, 0), -b(1, 0) / b(1, 1)};
}

DecoupledPlants decoupled_plants(double a33, double a44, const Eigen::Matrix2d& b, const Heli2DofDecoupler& d) {
  DecoupledPlants p;
  p.pitch = {b(0, 0) + b(0, 1) * d.gy, a33};  // G11 + G12 G_y (eq. 13)
  p.yaw = {b(1, 1) + b(1, 0) * d.gp, a44};    // G22 + G21 G_p (eq. 14)
  return p;
}

LpfPidGains heli2dof_table1_pitch_gains() { return {49.0, 45.0, 3.19, 0.01, 0.005, 0.0, 10.0, 24.0}; }
LpfPidGains heli2dof_table1_yaw_gains() { return {36.7, 18.0, 6.25, 0.01, 0.005, 0.0, 10.0, 24.0}; }

Heli2DofLpfPid::Heli2DofLpfPid(const LpfPidGains& pitch, const LpfPidGains& yaw, const Heli2DofDecoupler& d,
                               const Eigen::Vector2d& trim_v, double period_s)
    : pitch_(pitch, period_s), yaw_(yaw, period_s), d_(d), trim_(trim_v) {
  if (std::abs(1.0 - d.gp * d.gy) < 1e-9) throw std::invalid_argument("decoupler is singular");
}

Eigen::Vector2d Heli2DofLpfPid::update(double ref_pitch, double ref_yaw, double pitch, double yaw) {
  const double vp = pitch_.update(ref_pitch, pitch), vy = yaw_.update(ref_yaw, yaw);
  return trim_ + Eigen::Vector2d(vp + d_.gp * vy, d_.gy * vp + vy);
}

void Heli2DofLpfPid::preset(const Eigen::Vector2d& applied, double ref_pitch, double ref_yaw, double pitch, double yaw,
                            double pitch_rate, double yaw_rate) {
  // Undo the decoupler: [Vp; Vy] - trim = [1 gp; gy 1] [v_p; v_y].
  const Eigen::Vector2d dv = applied - trim_;
  const double det = 1.0 - d_.gp * d_.gy;
  const double vp = (dv[0] - d_.gp * dv[1]) / det, vy = (dv[1] - d_.gy * dv[0]) / det;
  pitch_.preset(vp, ref_pitch, pitch, pitch_rate);
  yaw_.preset(vy, ref_yaw, yaw, yaw_rate);
}

void Heli2DofLpfPid::reset() {
  pitch_.reset();
  yaw_.reset();
}

}  // namespace flight::control
