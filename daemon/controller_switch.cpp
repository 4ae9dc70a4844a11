#include "controller_switch.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "flight/rt/rt_thread.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {

namespace {
void copy_name(char (&dst)[32], const LoadedPlugin* p) {
  std::snprintf(dst, sizeof(dst), "%s", p && p->entry().name ? p->entry().name : "none");
}
// The 2-DOF helicopter's attitude error: pitch (nose up) and yaw from the attitude (yaw about
// world z, then pitch nose-up: a negative rotation about FLU y) against ref_pitch_rad, ref_yaw_rad.
double attitude_error(const flight_plugin_input& in) {
  const double w = in.attitude_q[0], x = in.attitude_q[1], y = in.attitude_q[2], z = in.attitude_q[3];
  const double pitch = -std::asin(std::clamp(-2.0 * (x * z - w * y), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  const double dp = pitch - in.ref_pitch_rad;
  const double dy = std::remainder(yaw - in.ref_yaw_rad, 2.0 * M_PI);
  return std::sqrt(dp * dp + dy * dy);
}
double tracking_error(const flight_plugin_input& in, bool attitude) {
  if (attitude) return attitude_error(in);
  const double dx = in.position_m[0] - in.ref_position_m[0], dy = in.position_m[1] - in.ref_position_m[1],
               dz = in.position_m[2] - in.ref_position_m[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
}  // namespace

const char* swap_result_name(SwapResult r) {
  switch (r) {
    case SwapResult::switched: return "switched";
    case SwapResult::refused: return "refused";
    case SwapResult::rolled_back: return "rolled_back";
  }
  return "?";
}

bool ControllerSwitch::offer(const LoadedPlugin* c, const SwapPolicy& policy, uint32_t id) {
  if (phase_ != Phase::idle || !c) {
    if (c) {
      current_ = SwapReport{};
      current_.id = id;
      copy_name(current_.from, active_);
      copy_name(current_.to, c);
      report(SwapResult::refused, true, "another swap is in progress");
      release(c);
    }
    return false;
  }
  policy_ = policy;
  swap_id_ = id;
  begin_shadow(c);
  current_ = SwapReport{};
  current_.id = id;
  copy_name(current_.from, active_);
  copy_name(current_.to, c);
  return true;
}

void ControllerSwitch::begin_shadow(const LoadedPlugin* c) {
  candidate_ = c;
  watch_on_flight_ = false;
  phase_ = Phase::shadow;
  cycles_in_phase_ = 0;
  shadow_started_ = false;
  watch_ = Watch{};
  err_before_max_ = 0.0;
  missed_at_offer_ = missed_total_;
}

int32_t ControllerSwitch::timed_step(const LoadedPlugin* p, const flight_plugin_input& in, flight_plugin_output& out,
                                     double& ns) {
  out = flight_plugin_output{};
  out.struct_size = sizeof(out);
  const int64_t t0 = rt::monotonic_ns();
  const int32_t rc = p->step(in, out);
  ns = static_cast<double>(rt::monotonic_ns() - t0);
  return rc;
}

bool ControllerSwitch::usable(int32_t rc, const flight_plugin_output& out, uint32_t expected) const {
  if (rc == FLIGHT_PLUGIN_ERROR || out.count != expected) return false;
  for (uint32_t i = 0; i < out.count; ++i)
    if (!std::isfinite(out.values[i])) return false;
  return true;
}

const char* ControllerSwitch::watch(Watch& w, int32_t rc, const flight_plugin_output& out, double ns) {
  w.step_max_ns = std::max(w.step_max_ns, ns);
  const bool ok = usable(rc, out, policy_.output_count());
  w.bad_output = ok ? 0 : w.bad_output + 1;
  const bool limits = ok && (policy_.motor_voltage
                                 ? std::abs(out.values[0]) <= policy_.max_voltage_v[0] &&
                                       std::abs(out.values[1]) <= policy_.max_voltage_v[1]
                                 : out.values[0] >= 0.0 && out.values[0] <= policy_.max_thrust_n);
  w.saturated = (rc == FLIGHT_PLUGIN_SATURATED || (ok && !limits)) ? w.saturated + 1 : 0;
  w.over_budget = ns > policy_.step_budget_s * 1e9 ? w.over_budget + 1 : 0;
  if (w.bad_output >= policy_.max_bad_cycles) return "non-finite or unusable output";
  if (w.saturated >= policy_.max_saturated_cycles) return "output saturated or outside the actuator limits";
  if (w.over_budget >= policy_.max_bad_cycles) return "step() over its time budget";
  return nullptr;
}

void ControllerSwitch::take_over(const LoadedPlugin* next, const flight_plugin_input& in,
                                 const flight_plugin_output& applied, flight_plugin_output& out, int64_t now_ns) {
  // The plugin's own handover sets its integrators and observers; whatever difference it leaves
  // between its first output and the one in force is carried as an offset that fades out, so the
  // output is continuous whatever the plugin manages.
  next->entry().handover(next->instance(), &in, &applied);
  double ns = 0.0;
  flight_plugin_output first;
  const int32_t rc = timed_step(next, in, first, ns);
  // An output in force that is itself unusable (the core holds the last good one, but a caller
  // might not) gives nothing to be continuous with.
  const uint32_t n = policy_.output_count();
  if (usable(rc, first, n) && usable(FLIGHT_PLUGIN_OK, applied, n)) {
    for (uint32_t i = 0; i < n; ++i) blend_offset_[i] = applied.values[i] - first.values[i];
    blend_left_ = policy_.blend_cycles;
  } else {
    blend_offset_ = {};
    blend_left_ = 0;
  }
  out = first;
  if (blend_left_ > 0)
    for (uint32_t i = 0; i < n; ++i) out.values[i] += blend_offset_[i];
  active_ = next;
  switched_now_ = true;
  current_.switch_ns = now_ns;
}

int32_t ControllerSwitch::step(const flight_plugin_input& in, const flight_plugin_output& applied,
                               flight_plugin_output& out, int64_t now_ns) {
  switched_now_ = false;
  if (watch_on_flight_ && phase_ == Phase::idle && previous_) {
    // Swapped in on the ground, flying now: the controller that flew before takes the first
    // shadow_cycles while the new one runs in its shadow, then the switch and its window, as for
    // a swap in flight. Nothing a swap on the ground skips is skipped.
    const LoadedPlugin* fresh = active_;
    active_ = previous_;
    previous_ = nullptr;
    begin_shadow(fresh);
  }
  const double err = tracking_error(in, policy_.motor_voltage);
  if (phase_ == Phase::shadow) {
    err_before_max_ = std::max(err_before_max_, err);
    if (cycles_in_phase_ >= policy_.shadow_cycles) {
      const LoadedPlugin* old = active_;
      take_over(candidate_, in, applied, out, now_ns);
      if (previous_) release(previous_);
      previous_ = old;
      candidate_ = nullptr;
      phase_ = Phase::window;
      cycles_in_phase_ = 0;
      shadow_due_ = false;
      watch_ = Watch{};
      err_at_switch_ = err;
      err_window_max_ = err;
      err_samples_ = {err, err, err};
      report(SwapResult::switched, false, "");
      return FLIGHT_PLUGIN_OK;
    }
    shadow_in_ = in;
    shadow_applied_ = applied;
    shadow_due_ = true;
  }

  if (!active_) return FLIGHT_PLUGIN_ERROR;
  double ns = 0.0;
  int32_t rc = timed_step(active_, in, out, ns);
  if (blend_left_ > 0 && usable(rc, out, policy_.output_count())) {
    const double w = static_cast<double>(--blend_left_) / std::max(1, policy_.blend_cycles);
    for (uint32_t i = 0; i < policy_.output_count(); ++i) out.values[i] += w * blend_offset_[i];
  }
  if (phase_ == Phase::window) {
    err_window_max_ = std::max(err_window_max_, err);
    const char* why = watch(watch_, rc, out, ns);
    char reason[96] = {};
    if (policy_.error_sample_cycles > 0 && cycles_in_phase_ % policy_.error_sample_cycles == 0) {
      err_samples_ = {err_samples_[1], err_samples_[2], err};
    }
    const bool growing = err_samples_[0] < err_samples_[1] && err_samples_[1] < err_samples_[2] && err >= err_samples_[2];
    if (!why && previous_ && growing && err > err_at_switch_ + policy_.max_error_growth_m) {
      std::snprintf(reason, sizeof(reason), "tracking error grew to %.2f m (%.2f m at the switch)", err, err_at_switch_);
    } else if (why) {
      std::snprintf(reason, sizeof(reason), "%s", why);
    }
    if (reason[0] && previous_) {
      // Back to the controller that flew before, bumpless the same way.
      const LoadedPlugin* bad = active_;
      take_over(previous_, in, applied, out, now_ns);
      previous_ = nullptr;
      release(bad);
      phase_ = Phase::idle;
      current_.deviation_m = std::max(0.0, err_window_max_ - err_before_max_);
      current_.missed_cycles = missed_total_ - missed_at_offer_;
      report(SwapResult::rolled_back, true, reason);
      return FLIGHT_PLUGIN_OK;
    }
    if (++cycles_in_phase_ >= policy_.window_cycles) {
      phase_ = Phase::idle;
      current_.deviation_m = std::max(0.0, err_window_max_ - err_before_max_);
      current_.missed_cycles = missed_total_ - missed_at_offer_;
      report(SwapResult::switched, true, "");
    }
  }
  return rc;
}

void ControllerSwitch::shadow_step() {
  if (!shadow_due_ || phase_ != Phase::shadow) return;
  shadow_due_ = false;
  if (!shadow_started_) {
    // The candidate starts its shadow run from the state it would have at a switch now, so
    // that what is checked is what would be flown.
    candidate_->entry().handover(candidate_->instance(), &shadow_in_, &shadow_applied_);
    shadow_started_ = true;
  }
  flight_plugin_output trial;
  double ns = 0.0;
  const int32_t rc = timed_step(candidate_, shadow_in_, trial, ns);
  current_.shadow_step_max_us = std::max(current_.shadow_step_max_us, ns * 1e-3);
  if (const char* why = watch(watch_, rc, trial, ns)) {
    char reason[96];
    std::snprintf(reason, sizeof(reason), "shadow run: %s", why);
    report(SwapResult::refused, true, reason);
    release(candidate_);
    candidate_ = nullptr;
    phase_ = Phase::idle;
  } else {
    ++cycles_in_phase_;
  }
}

void ControllerSwitch::idle(int64_t now_ns) {
  switched_now_ = false;
  shadow_due_ = false;
  blend_left_ = 0;
  if (phase_ == Phase::shadow) {
    // Nothing is flying on the active controller: take the candidate now.
    if (previous_) release(previous_);
    previous_ = active_;
    active_ = candidate_;
    candidate_ = nullptr;
    current_.switch_ns = now_ns;
    current_.missed_cycles = missed_total_ - missed_at_offer_;
    phase_ = Phase::idle;
    // With a controller to go back to, the shadow run and the window happen once it flies
    // (step()): the report is not final until then.
    watch_on_flight_ = previous_ != nullptr;
    report(SwapResult::switched, !watch_on_flight_,
           watch_on_flight_ ? "switched while not flying; shadow run and window when it flies" : "switched while not flying");
  } else if (phase_ == Phase::window) {
    // Landed or disarmed inside the window: nothing more to judge it by.
    phase_ = Phase::idle;
    current_.deviation_m = std::max(0.0, err_window_max_ - err_before_max_);
    current_.missed_cycles = missed_total_ - missed_at_offer_;
    report(SwapResult::switched, true, "window ended on the ground");
  }
}

void ControllerSwitch::set_output_step(double fraction) {
  current_.output_step = fraction;
  // The report written at the switch already went out; the final one carries the number.
}

void ControllerSwitch::release(const LoadedPlugin* p) {
  if (!p) return;
  released_[released_head_ % released_.size()] = p;
  ++released_head_;
}

void ControllerSwitch::report(SwapResult r, bool final, const char* reason) {
  current_.result = r;
  current_.final = final;
  current_.seq = ++report_seq_;
  std::snprintf(current_.reason, sizeof(current_.reason), "%s", reason);
  reports_[reports_head_ % reports_.size()] = current_;
  ++reports_head_;
}

bool ControllerSwitch::pop_released(const LoadedPlugin*& p) {
  if (released_tail_ == released_head_) return false;
  p = released_[released_tail_ % released_.size()];
  ++released_tail_;
  return true;
}

bool ControllerSwitch::pop_report(SwapReport& r) {
  if (reports_tail_ == reports_head_) return false;
  r = reports_[reports_tail_ % reports_.size()];
  ++reports_tail_;
  return true;
}

}  // namespace flight::daemon
