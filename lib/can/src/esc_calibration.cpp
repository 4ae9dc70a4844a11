#include "flight/can/esc_calibration.hpp"

#include <cmath>

#include "flight/can/messages.hpp"

namespace flight::can {

EscCalibration EscCalibration::linear(double max_rotor_speed_radps) {
  EscCalibration c;
  c.pts_ = {{0.0, 0.0}, {max_rotor_speed_radps, static_cast<double>(dronecan::kRawCommandMax)}};
  return c;
}

std::string EscCalibration::from_points(std::vector<std::pair<double, double>> points, EscCalibration& out) {
  if (points.size() < 2) return "an ESC calibration needs at least two (rotor speed, raw) points";
  for (size_t i = 0; i < points.size(); ++i) {
    const auto [w, r] = points[i];
    if (!std::isfinite(w) || !std::isfinite(r) || w < 0 || r < 0 || r > dronecan::kRawCommandMax)
      return "ESC calibration point " + std::to_string(i) + ": speed must be >= 0 and raw within 0..8191";
    if (i > 0 && !(w > points[i - 1].first && r > points[i - 1].second))
      return "ESC calibration points must increase in both speed and raw (point " + std::to_string(i) + ")";
  }
  out.pts_ = std::move(points);
  return "";
}

int EscCalibration::to_raw(double w) const {
  if (!(w > pts_.front().first)) return static_cast<int>(std::lround(pts_.front().second));
  for (size_t i = 1; i < pts_.size(); ++i) {
    if (w <= pts_[i].first) {
      const auto [w0, r0] = pts_[i - 1];
      const auto [w1, r1] = pts_[i];
      return static_cast<int>(std::lround(r0 + (r1 - r0) * (w - w0) / (w1 - w0)));
    }
  }
  return static_cast<int>(std::lround(pts_.back().second));
}

double EscCalibration::to_speed(int raw) const {
  const double r = raw;
  // Zero and negative (reverse) commands stop a rotor that is not reversible; below the first
  // point the ESC is taken to be linear from rest.
  if (r <= 0) return 0.0;
  if (r <= pts_.front().second) return pts_.front().first * r / pts_.front().second;
  for (size_t i = 1; i < pts_.size(); ++i) {
    if (r <= pts_[i].second) {
      const auto [w0, r0] = pts_[i - 1];
      const auto [w1, r1] = pts_[i];
      return w0 + (w1 - w0) * (r - r0) / (r1 - r0);
    }
  }
  return pts_.back().first;
}

}  // namespace flight::can
