#include "imu_channels.hpp"

#include <cmath>

namespace flight::modelfit {

ImuBias mean_offset(const std::vector<Eigen::Vector3d>& diff, const std::vector<double>& dt,
                    const std::vector<uint8_t>& use, double block_s) {
  ImuBias b;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), block = Eigen::Vector3d::Zero();
  double span = 0.0, block_span = 0.0;
  std::vector<Eigen::Vector3d> means;
  for (size_t k = 0; k < diff.size(); ++k) {
    if (!use[k] || !diff[k].allFinite()) continue;
    sum += dt[k] * diff[k];
    span += dt[k];
    block += dt[k] * diff[k];
    block_span += dt[k];
    if (block_span >= block_s) {
      means.push_back(block / block_span);
      block.setZero();
      block_span = 0.0;
    }
  }
  if (!(span > 0.0)) return b;
  b.value = sum / span;
  b.span_s = span;
  // Neighbouring blocks share little but a slow drift: their means are close to independent,
  // which single intervals (whose velocity noise is differenced) are not.
  if (means.size() >= 3) {
    Eigen::Vector3d ss = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& m : means) mean += m;
    mean /= static_cast<double>(means.size());
    for (const auto& m : means) ss += (m - mean).cwiseAbs2();
    const auto nb = static_cast<double>(means.size());
    b.stderr_ = (ss / (nb - 1.0) / nb).cwiseSqrt();
  }
  return b;
}

Eigen::Vector3d rates_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double h) {
  Eigen::Quaterniond d = a.normalized().conjugate() * b.normalized();
  if (d.w() < 0.0) d.coeffs() = -d.coeffs();  // q and -q are one attitude: take the short way
  const double s = d.vec().norm();
  const double scale = s < 1e-12 ? 2.0 : 2.0 * std::atan2(s, d.w()) / s;
  return scale * d.vec() / h;
}

}  // namespace flight::modelfit
