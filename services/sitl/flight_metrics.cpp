#include "flight_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace flight::sitl {

namespace {
double dist(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}
}  // namespace

std::vector<PhaseMetrics> phase_metrics(const std::vector<Sample>& samples, const std::vector<PhaseInfo>& phases,
                                        double band) {
  std::vector<PhaseMetrics> out(phases.size());
  for (size_t i = 0; i < phases.size(); ++i) {
    out[i].name = phases[i].name;
    out[i].type = phases[i].type;
  }
  std::vector<double> sq(phases.size(), 0.0), est_sq(phases.size(), 0.0), effort_sq(phases.size(), 0.0);
  std::vector<int> est_n(phases.size(), 0);
  std::vector<std::array<double, 3>> before(phases.size());  // reference just before the phase
  std::vector<bool> have_before(phases.size(), false);
  std::array<double, 3> last_ref{};
  bool have_last = false;
  int last_phase = -2;
  for (const auto& s : samples) {
    if (s.phase != last_phase && s.phase >= 0 && s.phase < static_cast<int>(phases.size())) {
      before[s.phase] = have_last ? last_ref : s.reference;
      have_before[s.phase] = true;
      out[s.phase].start_s = s.t_s;
    }
    last_phase = s.phase;
    last_ref = s.reference;
    have_last = true;
    if (s.phase < 0 || s.phase >= static_cast<int>(phases.size())) continue;
    auto& m = out[s.phase];
    const double e = dist(s.position, s.reference);
    sq[s.phase] += e * e;
    effort_sq[s.phase] += s.rotor_dev_radps * s.rotor_dev_radps;
    m.max_m = std::max(m.max_m, e);
    if (s.has_estimate) {
      const double ee = dist(s.estimate, s.position);
      est_sq[s.phase] += ee * ee;
      ++est_n[s.phase];
    }
    m.end_s = s.t_s;
    ++m.samples;
  }
  for (size_t i = 0; i < out.size(); ++i) {
    auto& m = out[i];
    if (m.samples > 0) m.rms_m = std::sqrt(sq[i] / m.samples);
    if (m.samples > 0) m.effort_rms_radps = std::sqrt(effort_sq[i] / m.samples);
    if (est_n[i] > 0) m.estimate_rms_m = std::sqrt(est_sq[i] / est_n[i]);
    if (m.type != "goto" || m.samples == 0 || !have_before[i]) continue;
    // Step response: progress along the direction from the previous reference to the target.
    std::array<double, 3> target{}, start = before[i];
    for (const auto& s : samples)
      if (s.phase == static_cast<int>(i)) {
        target = s.reference;
        break;
      }
    const double size = dist(target, start);
    if (size < 1e-6) continue;
    m.is_step = true;
    m.step_size_m = size;
    double max_progress = 0.0, last_out = m.start_s;
    bool ever_out = false;
    for (const auto& s : samples) {
      if (s.phase != static_cast<int>(i)) continue;
      double progress = 0.0;
      for (int k = 0; k < 3; ++k) progress += (s.position[k] - start[k]) * (target[k] - start[k]) / size;
      max_progress = std::max(max_progress, progress);
      if (dist(s.position, target) > band * size) {
        last_out = s.t_s;
        ever_out = true;
      }
    }
    m.overshoot_pct = std::max(0.0, (max_progress - size) / size * 100.0);
    m.settled = last_out < m.end_s;
    m.settling_s = ever_out ? last_out - m.start_s : 0.0;
  }
  return out;
}

nlohmann::json to_json(const PhaseMetrics& m) {
  nlohmann::json j = {{"type", m.type}, {"start_s", m.start_s}, {"duration_s", m.end_s - m.start_s},
                      {"rms_m", m.rms_m}, {"max_m", m.max_m}, {"estimate_rms_m", m.estimate_rms_m},
                      {"effort_rms_radps", m.effort_rms_radps}, {"samples", m.samples}};
  if (m.is_step) {
    j["step_size_m"] = m.step_size_m;
    j["overshoot_pct"] = m.overshoot_pct;
    j["settling_s"] = m.settling_s;
    j["settled"] = m.settled;
  }
  return j;
}

}  // namespace flight::sitl
