#pragma once
// IMU + motion-capture fusion: strapdown propagation with the IMU, and a constant-gain correction
// (a steady-state Kalman filter per axis) from each mocap pose at the time the pose was *seen*.
//
// Mocap arrives late (latency, network). The filter keeps a short history of its own states; a
// pose stamped t_s is compared with the state at t_s, and the correction is applied to that state
// and carried forward to every newer one (a linear shift: the dynamics between t_s and now are
// the same IMU integration either way). Samples older than the history, duplicates and samples
// out of order are dropped and counted.
#include <array>
#include <cstdint>
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flight::estimator {

struct FilterState {
  int64_t stamp_ns = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
};

struct FilterGains {
  double gravity = 9.81;
  // Continuous-time error dynamics s^2 + kp s + kv = 0 for position/velocity: 10 rad/s, zeta 0.7.
  double kp = 14.0;   // 1/s
  double kv = 100.0;  // 1/s^2
  double kq = 20.0;   // 1/s: attitude correction rate
  double mocap_period_s = 0.01;  // nominal, to turn continuous gains into per-sample ones
};

struct FilterStats {
  uint64_t imu = 0, mocap_used = 0, mocap_dropped_old = 0, mocap_dropped_order = 0;
  int64_t last_mocap_sample_ns = 0;
};

class PoseFilter {
 public:
  explicit PoseFilter(const FilterGains& g) : g_(g) {}

  void imu(int64_t stamp_ns, const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel);
  // Returns false when the pose was not used (too old, out of order, non-finite).
  bool mocap(int64_t sample_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

  [[nodiscard]] bool initialised() const { return initialised_; }
  [[nodiscard]] const FilterState& state() const { return now_; }
  [[nodiscard]] const Eigen::Vector3d& angular_velocity() const { return gyro_; }
  [[nodiscard]] const FilterStats& stats() const { return stats_; }

 private:
  static constexpr int kHistory = 512;  // ~1 s at 500 Hz
  FilterGains g_;
  bool initialised_ = false;
  FilterState now_;
  Eigen::Vector3d gyro_ = Eigen::Vector3d::Zero();
  std::array<FilterState, kHistory> hist_{};
  int head_ = 0, size_ = 0;
  FilterStats stats_;
};

}  // namespace flight::estimator
