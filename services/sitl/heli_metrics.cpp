#include "heli_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "flight/control/step_metrics.hpp"

namespace flight::sitl {

namespace {

double value(const AttitudeSample& s, int axis) { return axis == 0 ? s.pitch : s.yaw; }

// Index of the first sample at or after t.
size_t index_at(const std::vector<AttitudeSample>& v, double t) {
  return static_cast<size_t>(std::lower_bound(v.begin(), v.end(), t, [](const AttitudeSample& s, double x) { return s.t_s < x - 1e-9; }) -
                             v.begin());
}

}  // namespace

std::vector<AxisStepMetrics> attitude_step_metrics(const std::vector<AttitudeSample>& samples,
                                                   const mission::AttitudeSteps& steps, double dt_s, double band) {
  std::vector<AxisStepMetrics> out;
  const auto& st = steps.steps();
  for (size_t i = 1; i < st.size(); ++i) {
    const double t0 = st[i].t_s;
    double t1 = i + 1 < st.size() ? st[i + 1].t_s : steps.duration_s();
    for (const auto& p : steps.pulses())
      if (p.start_s > t0 && p.start_s < t1) t1 = p.start_s;
    const double before[2] = {st[i - 1].pitch_rad, st[i - 1].yaw_rad}, after[2] = {st[i].pitch_rad, st[i].yaw_rad};
    const bool moved[2] = {after[0] != before[0], after[1] != before[1]};
    const size_t a = index_at(samples, t0), b = index_at(samples, t1);
    if (a >= samples.size() || b <= a + 1) continue;
    for (int axis = 0; axis < 2; ++axis) {
      if (!moved[axis]) continue;
      AxisStepMetrics m;
      m.axis = axis == 0 ? "pitch" : "yaw";
      char name[48];
      std::snprintf(name, sizeof(name), "%s@%.1fs", m.axis.c_str(), t0);
      m.name = name;
      m.t_s = t0;
      m.end_s = t1;
      m.size_rad = after[axis] - before[axis];
      // Measured from where the axis was at the step, in the step's direction, so that a step
      // down or from a non-zero level reads like the in-process test's step from 0.
      const double sign = m.size_rad < 0 ? -1.0 : 1.0, y0 = value(samples[a], axis);
      std::vector<double> y;
      y.reserve(b - a);
      for (size_t k = a; k < b; ++k) y.push_back(sign * (value(samples[k], axis) - y0));
      const auto sm = control::step_metrics(y, dt_s, std::abs(m.size_rad), band);
      m.overshoot_pct = sm.overshoot_pct;
      m.rise_s = sm.rise_s;
      m.settling_s = sm.settling_s;
      m.iae = sm.iae;
      m.settled = sm.settled;
      m.final_rad = y0 + sign * sm.final_value;
      const int other = 1 - axis;
      if (moved[other]) {
        m.coupling_rad = -1.0;
      } else {
        const double o0 = value(samples[a], other);
        for (size_t k = a; k < b; ++k) m.coupling_rad = std::max(m.coupling_rad, std::abs(value(samples[k], other) - o0));
      }
      out.push_back(m);
    }
  }
  return out;
}

std::vector<PulseMetrics> pulse_metrics(const std::vector<AttitudeSample>& samples, const mission::AttitudeSteps& steps) {
  std::vector<PulseMetrics> out;
  for (const auto& p : steps.pulses()) {
    double t1 = steps.duration_s();
    for (const auto& s : steps.steps())
      if (s.t_s > p.start_s) {
        t1 = s.t_s;
        break;
      }
    const size_t a = index_at(samples, p.start_s), b = index_at(samples, t1);
    if (a >= samples.size() || b <= a + 1) continue;
    PulseMetrics m;
    m.axis = p.axis == 0 ? "pitch" : "yaw";
    m.t_s = p.start_s;
    m.amplitude_nm = p.amplitude_nm;
    const double y0 = value(samples[a], p.axis), ref = p.axis == 0 ? samples[a].ref_pitch : samples[a].ref_yaw;
    const double tol = std::max(0.02 * std::abs(ref), 1e-3);
    for (size_t k = a; k < b; ++k) {
      const double d = std::abs(value(samples[k], p.axis) - y0);
      m.peak_rad = std::max(m.peak_rad, d);
      if (std::abs(value(samples[k], p.axis) - ref) > tol) m.recovery_s = samples[k].t_s - p.start_s;
    }
    out.push_back(m);
  }
  return out;
}

nlohmann::json to_json(const AxisStepMetrics& m) {
  return {{"axis", m.axis},          {"t_s", m.t_s},           {"end_s", m.end_s},
          {"size_rad", m.size_rad},  {"overshoot_pct", m.overshoot_pct}, {"rise_s", m.rise_s},
          {"settling_s", m.settling_s}, {"iae", m.iae},        {"final_rad", m.final_rad},
          {"settled", m.settled},    {"coupling_rad", m.coupling_rad}};
}

nlohmann::json to_json(const PulseMetrics& m) {
  return {{"axis", m.axis}, {"t_s", m.t_s}, {"amplitude_nm", m.amplitude_nm}, {"peak_rad", m.peak_rad},
          {"recovery_s", m.recovery_s}};
}

}  // namespace flight::sitl
