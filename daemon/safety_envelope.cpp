#include "safety_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace flight::daemon {

namespace {
bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

std::string check_envelope(const SafetyEnvelope& e) {
  for (double v : {e.center_m[0], e.center_m[1], e.min_m[0], e.min_m[1], e.max_m[0], e.max_m[1]})
    if (!std::isfinite(v) || std::abs(v) > 1e4) return "envelope: fence coordinates must be finite and within 10 km";
  if (e.shape == FenceShape::cylinder && !(finite_positive(e.radius_m) && e.radius_m <= 1e4))
    return "envelope.radius_m must be in (0, 10000]";
  if (e.shape == FenceShape::box && !(e.min_m[0] < e.max_m[0] && e.min_m[1] < e.max_m[1]))
    return "envelope: the box's min_m must be below its max_m on x and y";
  if (!(finite_positive(e.max_altitude_m) && e.max_altitude_m <= 1e4)) return "envelope.max_altitude_m must be in (0, 10000]";
  if (!(e.max_tilt_rad >= 0.1 && e.max_tilt_rad <= 1.5)) return "envelope.max_tilt_deg must be in [6, 86]";
  if (!(e.max_speed_mps >= 0.5 && e.max_speed_mps <= 100.0)) return "envelope.max_speed_mps must be in [0.5, 100]";
  if (!(e.max_rotor_spread > 0.1 && e.max_rotor_spread <= 1.0)) return "envelope.max_rotor_spread must be in (0.1, 1]";
  if (!(e.rotor_spread_s >= 0.01 && e.rotor_spread_s <= 5.0)) return "envelope.rotor_spread_s must be in [0.01, 5]";
  if (!(e.max_output_ratio >= 1.0 && e.max_output_ratio <= 1e3)) return "envelope.max_output_ratio must be in [1, 1000]";
  if (e.max_unreachable_cycles < 1 || e.max_unreachable_cycles > 1000)
    return "envelope.max_unreachable_cycles must be in [1, 1000]";
  if (!(e.fallback_hold_s >= 0.0 && e.fallback_hold_s <= 60.0)) return "envelope.fallback_hold_s must be in [0, 60]";
  return {};
}

std::string check_watchdog(const Watchdog& w, double period_s) {
  if (!(w.step_budget > 0.0 && w.step_budget <= 1.0)) return "watchdog.step_budget must be in (0, 1]";
  if (w.max_slow_steps < 1 || w.max_slow_steps > 1000) return "watchdog.max_slow_steps must be in [1, 1000]";
  if (w.max_overruns < 1 || w.max_overruns > 1000) return "watchdog.max_overruns must be in [1, 1000]";
  // Counted in cycles, so the same numbers act sooner at a faster loop; at the slowest loop rate
  // (10 Hz) the limits still bound the time a slow controller flies to a few seconds.
  if (std::max(w.max_slow_steps, w.max_overruns) * period_s > 5.0)
    return "watchdog: max_slow_steps and max_overruns must each span at most 5 s of loop periods";
  return {};
}

const char* fence_breach(const SafetyEnvelope& e, const std::array<double, 3>& p, char* buf, size_t size) {
  if (p[2] > e.max_altitude_m) {
    std::snprintf(buf, size, "altitude %.2f m above the fence's %.2f m", p[2], e.max_altitude_m);
    return buf;
  }
  if (e.shape == FenceShape::cylinder) {
    const double r = std::hypot(p[0] - e.center_m[0], p[1] - e.center_m[1]);
    if (!(r <= e.radius_m)) {
      std::snprintf(buf, size, "%.2f m from the fence's centre, radius %.2f m", r, e.radius_m);
      return buf;
    }
    return nullptr;
  }
  for (int i = 0; i < 2; ++i)
    if (!(p[i] >= e.min_m[i] && p[i] <= e.max_m[i])) {
      std::snprintf(buf, size, "%c = %.2f m outside the fence's [%.2f, %.2f] m", "xy"[i], p[i], e.min_m[i], e.max_m[i]);
      return buf;
    }
  return nullptr;
}

std::array<double, 3> clamp_into_fence(const SafetyEnvelope& e, const std::array<double, 3>& p, double margin_m) {
  std::array<double, 3> q = p;
  q[2] = std::min(q[2], std::max(0.0, e.max_altitude_m - margin_m));
  if (e.shape == FenceShape::cylinder) {
    const double dx = p[0] - e.center_m[0], dy = p[1] - e.center_m[1];
    const double r = std::hypot(dx, dy), room = std::max(0.0, e.radius_m - margin_m);
    if (r > room) {
      q[0] = e.center_m[0] + dx * room / r;
      q[1] = e.center_m[1] + dy * room / r;
    }
    return q;
  }
  for (int i = 0; i < 2; ++i) {
    const double lo = e.min_m[i] + margin_m, hi = e.max_m[i] - margin_m;
    q[i] = lo <= hi ? std::clamp(p[i], lo, hi) : 0.5 * (e.min_m[i] + e.max_m[i]);
  }
  return q;
}

const char* mission_outside_fence(const mission::Mission& m, const SafetyEnvelope& e, const std::array<double, 3>& origin,
                                  char* buf, size_t size) {
  const double end = m.duration_s();
  char why[96];
  for (double t = 0.0;; t += 0.02) {
    const double at = std::min(t, end);
    const auto r = m.reference(at, origin);
    if (fence_breach(e, r.position_m, why, sizeof why)) {
      std::snprintf(buf, size, "%.2f s in, at (%.2f, %.2f, %.2f): %s", at, r.position_m[0], r.position_m[1], r.position_m[2], why);
      return buf;
    }
    if (at >= end) return nullptr;
  }
}

std::string mission_points_outside_fence(const mission::Mission& m, const SafetyEnvelope& e) {
  char why[96];
  for (size_t i = 0; i < m.items().size(); ++i) {
    const auto& item = m.items()[i];
    std::vector<std::array<double, 3>> points = item.points;
    if (item.type == mission::ItemType::go_to) points.push_back(item.position_m);
    for (const auto& p : points)
      if (fence_breach(e, p, why, sizeof why))
        return "mission '" + m.name() + "' item " + std::to_string(i + 1) + " (" + item.name + ") goes outside the geofence: " +
               why;
  }
  return {};
}

std::array<double, 4> wrench_reach(const model::VehicleModel& m) {
  const auto a = m.allocation();
  const double w2 = m.rotor_speed_max_radps * m.rotor_speed_max_radps;
  std::array<double, 4> reach{};
  for (int i = 0; i < 4; ++i) reach[static_cast<size_t>(i)] = a.row(i).cwiseAbs().sum() * w2;
  return reach;
}

}  // namespace flight::daemon
