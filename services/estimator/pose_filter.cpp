#include "pose_filter.hpp"

#include <cmath>

namespace flight::estimator {

namespace {
Eigen::Quaterniond exp_map(const Eigen::Vector3d& r) {
  const double a = r.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, r / a));
}
Eigen::Vector3d log_map(const Eigen::Quaterniond& q) {
  Eigen::AngleAxisd aa(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}
}  // namespace

void PoseFilter::imu(int64_t stamp_ns, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel) {
  if (!gyro.allFinite() || !accel.allFinite()) return;
  gyro_ = gyro;
  ++stats_.imu;
  if (!initialised_) {
    now_.stamp_ns = stamp_ns;
    return;
  }
  const double dt = static_cast<double>(stamp_ns - now_.stamp_ns) * 1e-9;
  if (dt <= 0.0 || dt > 0.1) {
    now_.stamp_ns = stamp_ns;  // a gap: restart the integration rather than take one huge step
  } else {
    const Eigen::Vector3d a_world = now_.q * accel - Eigen::Vector3d(0, 0, g_.gravity);
    now_.p += now_.v * dt + 0.5 * a_world * dt * dt;
    now_.v += a_world * dt;
    now_.q = (now_.q * exp_map(gyro * dt)).normalized();
    now_.stamp_ns = stamp_ns;
  }
  hist_[head_] = now_;
  head_ = (head_ + 1) % kHistory;
  if (size_ < kHistory) ++size_;
}

bool PoseFilter::mocap(int64_t sample_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!p.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.1) return false;
  if (stats_.mocap_used > 0 && sample_ns <= stats_.last_mocap_sample_ns) {
    ++stats_.mocap_dropped_order;
    return false;
  }
  if (!initialised_) {
    now_.p = p;
    now_.v.setZero();
    now_.q = q.normalized();
    initialised_ = true;
    stats_.last_mocap_sample_ns = sample_ns;
    ++stats_.mocap_used;
    return true;
  }
  // Find the newest stored state not after the sample time.
  int idx = -1;
  for (int i = 0; i < size_; ++i) {
    const int k = (head_ - 1 - i + kHistory) % kHistory;
    if (hist_[k].stamp_ns <= sample_ns) {
      idx = k;
      break;
    }
  }
  const FilterState& then = idx >= 0 ? hist_[idx] : now_;
  if (idx < 0 && sample_ns < now_.stamp_ns) {
    ++stats_.mocap_dropped_old;
    return false;
  }
  const double h = g_.mocap_period_s;
  const Eigen::Vector3d e = p - then.p;
  const Eigen::Vector3d dp = g_.kp * h * e, dv = g_.kv * h * e;
  const Eigen::Quaterniond dq = exp_map(std::min(1.0, g_.kq * h) * log_map(then.q.conjugate() * q.normalized()));
  // Shift the state at the sample time and every newer one by the same correction.
  auto shift = [&](FilterState& s) {
    const double age = static_cast<double>(s.stamp_ns - then.stamp_ns) * 1e-9;
    s.p += dp + dv * age;
    s.v += dv;
    s.q = (s.q * dq).normalized();
  };
  if (idx >= 0) {
    for (int i = 0; i < size_; ++i) {
      const int k = (head_ - 1 - i + kHistory) % kHistory;
      if (hist_[k].stamp_ns < then.stamp_ns) break;
      shift(hist_[k]);
    }
  }
  shift(now_);
  stats_.last_mocap_sample_ns = sample_ns;
  ++stats_.mocap_used;
  return true;
}

}  // namespace flight::estimator
