#include "time_join.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace flight::modelfit {

namespace {

// Never trust a hold for less than this, whatever the stream's rate: scheduling jitter on a
// loaded machine reaches tens of milliseconds without the data being wrong.
constexpr double kMinHold_s = 0.05;
// Periods of its own stream a held value stays trusted.
constexpr double kHoldPeriods = 5.0;
// Below this share of airborne samples with a fresh rotor speed, speeds are not used at all:
// filling the holes from the commands would mix two models of the motor. The same share holds
// for the IMU: filling its holes from the state's differences would mix two noise floors.
constexpr double kMinSpeedShare = 0.95;
// How far from a state, in periods of the IMU's stream, its nearest sample may be.
constexpr double kImuNearPeriods = 1.5;

enum class Gap : uint8_t { none, states, command, speed, imu };

const char* why(Gap g) {
  switch (g) {
    case Gap::states: return "no state recorded";
    case Gap::command: return "no fresh actuator command";
    case Gap::speed: return "no fresh motor feedback";
    case Gap::imu: return "no IMU sample near it";
    default: return "";
  }
}

template <typename T>
double median_period(const std::vector<T>& s) {
  std::vector<double> d;
  for (size_t k = 1; k < s.size(); ++k) d.push_back(s[k].t - s[k - 1].t);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

template <typename T>
double max_hold(const std::vector<T>& s) {
  return std::max(kMinHold_s, kHoldPeriods * median_period(s));
}

// The sample nearest to t, or end() when none is within `near`.
std::vector<TimedImu>::const_iterator nearest(const std::vector<TimedImu>& s, double t, double near) {
  auto it = std::lower_bound(s.begin(), s.end(), t, [](const TimedImu& r, double x) { return r.t < x; });
  if (it != s.begin() && (it == s.end() || t - std::prev(it)->t < it->t - t)) it = std::prev(it);
  return it != s.end() && std::abs(it->t - t) <= near ? it : s.end();
}

// The last value stamped at or before t.
std::vector<TimedRotors>::const_iterator held_at(const std::vector<TimedRotors>& s, double t) {
  auto it = std::upper_bound(s.begin(), s.end(), t, [](double x, const TimedRotors& r) { return x < r.t; });
  return it == s.begin() ? s.end() : std::prev(it);
}

// Time-weighted mean over [a, b] of the held values; false when some part of it is not covered
// by a value younger than `hold`.
bool held_mean(const std::vector<TimedRotors>& s, double a, double b, double hold, Rotors& mean) {
  auto it = held_at(s, a);
  if (it == s.end()) return false;
  if (b <= a) {
    mean = it->r;
    return a - it->t <= hold;
  }
  Rotors acc{};
  for (double from = a;;) {
    const auto next = std::next(it);
    const double to = next != s.end() && next->t < b ? next->t : b;
    if (to - it->t > hold) return false;
    for (size_t i = 0; i < acc.size(); ++i) acc[i] += it->r[i] * (to - from);
    if (to >= b) break;
    from = to;
    it = next;
  }
  for (size_t i = 0; i < acc.size(); ++i) mean[i] = acc[i] / (b - a);
  return true;
}

void by_time(std::vector<TimedRotors>& s) {
  std::stable_sort(s.begin(), s.end(), [](const TimedRotors& a, const TimedRotors& b) { return a.t < b.t; });
}

}  // namespace

std::string join_on_time(std::vector<TimedState> states, std::vector<TimedRotors> commands,
                         std::vector<TimedRotors> speeds, std::vector<TimedImu> imu, FlightLog& out,
                         SourceReport& report) {
  std::stable_sort(states.begin(), states.end(), [](const TimedState& a, const TimedState& b) { return a.t < b.t; });
  // A state sent again (a lost acknowledgment) repeats its time: keep the first.
  states.erase(std::unique(states.begin(), states.end(), [](const TimedState& a, const TimedState& b) { return a.t == b.t; }),
               states.end());
  by_time(commands);
  by_time(speeds);
  std::stable_sort(imu.begin(), imu.end(), [](const TimedImu& a, const TimedImu& b) { return a.t < b.t; });
  if (states.size() < 2 || commands.empty()) return "nothing to join on time";
  const double state_gap = max_hold(states), command_hold = max_hold(commands);
  const double speed_hold = speeds.empty() ? 0.0 : max_hold(speeds);
  const size_t n = states.size();
  const double t0 = states.front().t;

  std::vector<Gap> gap(n, Gap::none);
  std::vector<Rotors> cmd(n), spd(n);
  std::vector<uint8_t> fresh_speed(n, 0), fresh_imu(n, 0);
  std::vector<TimedImu> imu_at(n);
  const double imu_near = kImuNearPeriods * median_period(imu);
  size_t airborne_samples = 0, with_speed = 0, with_imu = 0;
  for (size_t k = 0; k < n; ++k) {
    const double a = states[k].t, b = k + 1 < n ? states[k + 1].t : a;
    if (b - a > state_gap) gap[k] = Gap::states;
    if (!held_mean(commands, a, b, command_hold, cmd[k])) {
      // Left out of the fit, but the motor model still runs through it: on the last command
      // known, not on zeros it would take long to spin up from.
      const auto last = held_at(commands, a);
      cmd[k] = last != commands.end() ? last->r : Rotors{};
      if (gap[k] == Gap::none) gap[k] = Gap::command;
    }
    if (!speeds.empty())
      if (const auto it = held_at(speeds, a); it != speeds.end() && a - it->t <= speed_hold) spd[k] = it->r, fresh_speed[k] = 1;
    if (!fresh_speed[k] && states[k].has_rotor) spd[k] = states[k].rotor, fresh_speed[k] = 1;  // the simulator's feedback is its truth
    if (const auto it = nearest(imu, a, imu_near); it != imu.end()) imu_at[k] = *it, fresh_imu[k] = 1;
    if (states[k].airborne) ++airborne_samples, with_speed += fresh_speed[k], with_imu += fresh_imu[k];
  }
  const bool use_speeds = !speeds.empty() && airborne_samples > 0 &&
                          static_cast<double>(with_speed) >= kMinSpeedShare * static_cast<double>(airborne_samples);
  if (!speeds.empty() && !use_speeds)
    report.warnings.push_back("motor feedback covers too little of the flight; rotor speeds are not used");
  if (use_speeds) {
    // A missing speed is held over from the one before, and its sample left out of the fit.
    for (size_t k = 0; k < n; ++k)
      if (!fresh_speed[k]) {
        if (k > 0) spd[k] = spd[k - 1];
        if (gap[k] == Gap::none) gap[k] = Gap::speed;
      }
  }
  const bool use_imu = !imu.empty() && airborne_samples > 0 &&
                       static_cast<double>(with_imu) >= kMinSpeedShare * static_cast<double>(airborne_samples);
  if (use_imu)
    for (size_t k = 0; k < n; ++k)
      if (!fresh_imu[k] && gap[k] == Gap::none) gap[k] = Gap::imu;

  out = FlightLog{};
  std::vector<uint8_t> in_air(n);
  for (size_t k = 0; k < n; ++k) {
    const auto& s = states[k];
    in_air[k] = s.airborne ? 1 : 0;
    out.t.push_back(s.t - t0);
    out.position.push_back(s.p);
    out.velocity.push_back(s.v);
    out.attitude.push_back(s.q);
    out.omega.push_back(s.w);
    out.command.push_back(cmd[k]);
    if (use_speeds) out.speed.push_back(spd[k]);
    if (use_imu) {
      const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      out.accel.push_back(fresh_imu[k] ? imu_at[k].accel : nan);
      out.gyro.push_back(fresh_imu[k] ? imu_at[k].gyro : nan);
    }
    out.airborne.push_back(s.airborne && gap[k] == Gap::none ? 1 : 0);
  }
  report.join = "time";
  report.airborne_s = airborne_seconds(out.t, in_air);
  report.used_s = airborne_seconds(out.t, out.airborne);
  // The longest run of airborne intervals left out, for the error that says why.
  double longest = 0.0, run = 0.0, run_from = 0.0;
  Gap run_why = Gap::none;
  for (size_t k = 0; k + 1 < n; ++k) {
    const bool lost = in_air[k] && in_air[k + 1] && !(out.airborne[k] && out.airborne[k + 1]);
    if (!lost) {
      run = 0.0;
      continue;
    }
    const Gap g = gap[k] != Gap::none ? gap[k] : gap[k + 1];
    if (run == 0.0) run_from = out.t[k], run_why = g;
    run += out.t[k + 1] - out.t[k];
    if (run > longest) {
      longest = run;
      char buf[200];
      std::snprintf(buf, sizeof buf, "%.2f s from t = %.2f s with %s (a hold is trusted for %.3f s)", run, run_from, why(run_why),
                    run_why == Gap::states ? state_gap
                    : run_why == Gap::speed ? speed_hold
                    : run_why == Gap::imu   ? imu_near
                                            : command_hold);
      report.unusable = buf;
    }
  }
  return {};
}

}  // namespace flight::modelfit
