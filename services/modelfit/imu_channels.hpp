#pragma once
// The IMU's part in the replay. A velocity differenced over one sample period carries the
// velocity's noise divided by that period (an estimator's or a mocap's: on a real flight ten times
// the accelerometer's); an accelerometer measures the specific force itself, but with a bias.
// The bias is taken from kinematics, not from the model: over a flight, the specific force the
// velocity differences imply and the one the accelerometer reads differ on average only by it,
// and the velocity's noise cancels in that average (its differences sum to the change over the
// flight). Fitting the bias against the nominal model instead would let it absorb a thrust or
// mass error, which is what the diagnosis is looking for. Gyro rates likewise against the rates
// that the attitude's differences imply.
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace flight::modelfit {

struct ImuBias {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  // From the spread of the means over blocks of about a second; NaN with fewer than 3 blocks.
  Eigen::Vector3d stderr_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double span_s = 0.0;  // time it was estimated over
};

// The time-weighted mean of diff over the intervals where use is set (and diff is finite).
ImuBias mean_offset(const std::vector<Eigen::Vector3d>& diff, const std::vector<double>& dt,
                    const std::vector<uint8_t>& use, double block_s = 1.0);

// Body rates that turn a into b over h (rotation vector of a^-1 b, divided by h).
Eigen::Vector3d rates_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double h);

}  // namespace flight::modelfit
