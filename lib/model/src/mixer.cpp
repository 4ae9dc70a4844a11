#include "flight/model/mixer.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/LU>

namespace flight::model {

Mixer::Mixer(const VehicleModel& m)
    : n_(m.rotor_count),
      w_min_sq_(m.rotor_speed_min_radps * m.rotor_speed_min_radps),
      w_max_sq_(m.rotor_speed_max_radps * m.rotor_speed_max_radps),
      w_min_(m.rotor_speed_min_radps),
      w_max_(m.rotor_speed_max_radps) {
  const auto a = m.allocation();
  // Minimum-norm right inverse A^T (A A^T)^-1: for four rotors it is the exact inverse.
  const Eigen::Matrix4d aat = a * a.transpose();
  const Eigen::MatrixXd inv = a.transpose() * aat.inverse();
  inverse_.setZero();
  inverse_.topRows(n_) = inv;
}

bool Mixer::mix(const Eigen::Vector4d& wrench, double* out_radps) const {
  bool clean = true;
  for (int i = 0; i < n_; ++i) {
    double sq = inverse_.row(i).dot(wrench);
    if (!std::isfinite(sq)) {  // a non-finite request is replaced, so it is not a clean mix
      sq = w_min_sq_;
      clean = false;
    }
    if (sq < w_min_sq_ || sq > w_max_sq_) clean = false;
    sq = std::clamp(sq, w_min_sq_, w_max_sq_);
    out_radps[i] = std::clamp(std::sqrt(sq), w_min_, w_max_);
  }
  return clean;
}

}  // namespace flight::model
