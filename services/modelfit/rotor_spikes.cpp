#include "rotor_spikes.hpp"

#include <algorithm>
#include <cmath>

namespace flight::modelfit {

namespace {

// Neighbours on each side of the median a sample is compared with. A median follows a step of
// the motor (more than half the window is on its new level at once) but not a lone sample.
constexpr size_t kHalfWindow = 3;
// How far from that median a sample may be: a share of the speed, and a floor for slow rotors.
constexpr double kSpikeShare = 0.5, kSpikeFloor_radps = 200.0;

}  // namespace

size_t reject_rotor_spikes(std::vector<Rotors>& speed, int rotors, double max_radps) {
  const size_t n = speed.size();
  size_t rejected = 0;
  std::vector<uint8_t> bad(n);
  std::vector<double> window;
  for (size_t i = 0; i < static_cast<size_t>(rotors); ++i) {
    for (size_t k = 0; k < n; ++k) {
      const double w = speed[k][i];
      bad[k] = !std::isfinite(w) || std::abs(w) > max_radps;
    }
    for (size_t k = 0; k < n; ++k) {
      if (bad[k]) continue;
      window.clear();
      for (size_t j = k >= kHalfWindow ? k - kHalfWindow : 0; j < std::min(n, k + kHalfWindow + 1); ++j)
        if (j != k && !bad[j]) window.push_back(speed[j][i]);
      if (window.size() < 2) continue;
      std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2), window.end());
      const double med = window[window.size() / 2];
      if (std::abs(speed[k][i] - med) > std::max(kSpikeShare * std::abs(med), kSpikeFloor_radps)) bad[k] = 1;
    }
    // Interpolate each rejected run from the kept samples on both sides (held at the ends).
    size_t prev = n;  // last kept sample
    for (size_t k = 0; k < n; ++k) {
      if (!bad[k]) {
        prev = k;
        continue;
      }
      ++rejected;
      size_t next = k;
      while (next < n && bad[next]) ++next;
      for (size_t j = k; j < next; ++j) {
        if (prev == n && next == n) break;  // nothing kept: leave it, the count says so
        if (prev == n) speed[j][i] = speed[next][i];
        else if (next == n) speed[j][i] = speed[prev][i];
        else {
          const double a = static_cast<double>(j - prev) / static_cast<double>(next - prev);
          speed[j][i] = (1 - a) * speed[prev][i] + a * speed[next][i];
        }
      }
      rejected += next - k - 1;
      k = next - 1;
    }
  }
  return rejected;
}

}  // namespace flight::modelfit
