#include "formation_report.hpp"

#include <cmath>
#include <limits>

namespace flight::sitl {

Separation min_separation(const std::vector<const std::vector<TruthPoint>*>& tracks, double safety_m) {
  Separation s;
  const size_t n = tracks.size();
  if (n < 2 || tracks[0]->empty()) return s;
  std::vector<size_t> at(n, 0);
  double best = std::numeric_limits<double>::infinity();
  int64_t prev_stamp = 0, next_series = std::numeric_limits<int64_t>::min();
  bool prev_below = false;
  for (const auto& t0 : *tracks[0]) {
    // Each track's newest sample not after t0.
    bool all = true;
    for (size_t k = 1; k < n; ++k) {
      const auto& tr = *tracks[k];
      while (at[k] + 1 < tr.size() && tr[at[k] + 1].stamp_ns <= t0.stamp_ns) ++at[k];
      if (tr.empty() || tr[at[k]].stamp_ns > t0.stamp_ns) all = false;
    }
    if (!all) continue;
    double now_min = std::numeric_limits<double>::infinity();
    int na = -1, nb = -1;
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        const auto& p = i == 0 ? t0.p : (*tracks[i])[at[i]].p;
        const auto& q = (*tracks[j])[at[j]].p;
        const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
        if (d < now_min) {
          now_min = d;
          na = static_cast<int>(i);
          nb = static_cast<int>(j);
        }
      }
    if (now_min < best) {
      best = now_min;
      s.min_m = now_min;
      s.stamp_ns = t0.stamp_ns;
      s.a = na;
      s.b = nb;
    }
    if (prev_below && prev_stamp) s.below_s += static_cast<double>(t0.stamp_ns - prev_stamp) * 1e-9;
    prev_below = now_min < safety_m;
    prev_stamp = t0.stamp_ns;
    if (t0.stamp_ns >= next_series) {
      s.series.emplace_back(t0.stamp_ns, now_min);
      next_series = t0.stamp_ns + 100'000'000;
    }
  }
  return s;
}

}  // namespace flight::sitl
