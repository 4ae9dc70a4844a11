#pragma once
// Sliding-mode altitude control, seed 000 eq. 17-19:
//   s1 = c1 e1 + e2,   e1 = z_r - z,   e2 = z_r' - z'                               (17)
//   s1' = -eps1 sgn(s1) - k1 s1                                                      (18)
//   U1 = m / (cos(phi) cos(theta)) [c1 e2 + z_r'' + eps1 sgn(s1) + k1 s1 + g]       (19)
// sgn() is replaced by a saturation s/boundary inside a thin boundary layer, the usual way to
// avoid chattering the motors at loop rate; boundary -> 0 recovers (19) exactly.
#include <algorithm>
#include <cmath>

namespace flight::control {

struct SlidingModeAltitudeGains {
  double c1 = 2.0;        // 1/s: slope of the sliding surface
  double k1 = 3.0;        // 1/s: proportional reaching rate
  double eps1 = 0.3;      // m/s^2: switching gain, bounds the disturbance it rejects
  double boundary = 0.2;  // m/s: boundary-layer half width
  double max_tilt_compensation = 2.0;  // cap on 1/(cos phi cos theta)
};

// Returns collective thrust in N.
inline double sliding_mode_altitude(const SlidingModeAltitudeGains& g, double mass_kg, double gravity,
                                    double z_ref, double vz_ref, double az_ref, double z, double vz,
                                    double roll, double pitch) {
  const double e1 = z_ref - z;
  const double e2 = vz_ref - vz;
  const double s1 = g.c1 * e1 + e2;
  const double sat = g.boundary > 0.0 ? std::clamp(s1 / g.boundary, -1.0, 1.0) : (s1 > 0) - (s1 < 0);
  const double tilt = std::min(1.0 / std::max(std::cos(roll) * std::cos(pitch), 1e-3), g.max_tilt_compensation);
  return mass_kg * tilt * (g.c1 * e2 + az_ref + g.eps1 * sat + g.k1 * s1 + gravity);
}

}  // namespace flight::control
