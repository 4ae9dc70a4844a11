// The 2-DOF helicopter of seed 002 as a flightd vehicle: FlightCore's cycle for a model file of
// kind heli2dof. What differs from a multirotor, and why:
//
// - Output. The plugin's FLIGHT_OUTPUT_MOTOR_VOLTAGE values [Vp, Vy] go to the motors as they are
//   (no mixer), each clamped to the model's amplifier limits +-voltage_max_v; a non-finite value
//   that reaches this point becomes 0 V (an unusable output is replaced by the last good one
//   first, as for every vehicle).
// - References. A pitch/yaw step file (lib/mission/attitude_steps.hpp) instead of a mission:
//   ref_pitch_rad and ref_yaw_rad of the plugin input; the phase is the index of the step in
//   force. At its end the last reference is held (mission complete), as a multirotor mission
//   that does not land holds its last point. Armed without a file: pitch 0, the yaw at arming.
// - No ground. The body turns on a fixed stand: no take-off, touch-down or landing detection,
//   and position setpoints, follow mode and the mocap-loss hold mean nothing here (refused).
// - Failsafe. "Hover" or "land" do not exist on a stand; the safe state is the motors off. A
//   stale or invalid estimate, mocap lost (the estimate still valid on the IMU), or unusable
//   controller output five cycles in a row ramp both voltages linearly from what they were to
//   0 V over failsafe.descent_s, with the controller no longer stepped, then disarm: the body
//   sinks onto its lower pitch stop instead of dropping onto it. `land` does the same on request
//   (mode failsafe_land). Disarm is immediate, as always.
#include <algorithm>
#include <cmath>

#include "flight_core.hpp"
#include "plugin_guard.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {

namespace {
double seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
constexpr int kMaxPluginErrors = 5;  // as for multirotors (flight_core.cpp)
constexpr double kSafeVoltage_v = 0.0;
}  // namespace

double FlightCore::heli_yaw() const {
  const auto& q = est_.attitude_q;
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

bool FlightCore::heli_command(const CommandEvent& ev, int64_t now_ns) {
  switch (ev.kind) {
    case CommandEvent::arm:
    case CommandEvent::start_mission:
      if (arming_refused(now_ns)) {
        refuse();
        return true;
      }
      if (ev.kind == CommandEvent::start_mission && !ev.attitude_steps) {
        event("mission refused: a 2-DOF helicopter flies a pitch/yaw step file (kind attitude_steps)");
        refuse();
        return true;
      }
      if (mode_ == Mode::disarmed) {
        origin_ = est_.position_m;
        hold_ = origin_;
        hold_pitch_ = 0.0;
        hold_yaw_ = heli_yaw();
        mission_complete_ = false;
        consecutive_plugin_errors_ = 0;
        if (!PluginGuard::run([&] {
              if (const LoadedPlugin* p = switch_.active()) p->entry().reset(p->instance());
            })) {
          ++counters_.plugin_crashes;
          event("arming refused: the controller crashed in reset() (%s); restart flightd",
                PluginGuard::cause_name(PluginGuard::last_cause()));
          refuse(CommandCode::crashed);
          return true;
        }
        mode_ = Mode::armed_idle;
        event("armed (2-DOF helicopter: holding pitch 0, yaw %.3f rad)", hold_yaw_);
      } else if (ev.kind == CommandEvent::arm) {
        event("already armed (%s)", mode_name(mode_));
        result_.code = CommandCode::already;
      }
      if (ev.kind == CommandEvent::start_mission && is_failsafe(mode_)) {
        event("step file refused: vehicle is %s", mode_name(mode_));
        refuse();
      } else if (ev.kind == CommandEvent::start_mission) {
        steps_ = ev.attitude_steps;
        mission_start_ns_ = now_ns;
        last_phase_ = -1;
        mode_ = Mode::mission;
        event("step file '%s' started", steps_->name().c_str());
      }
      return true;
    case CommandEvent::setpoint:
      event("setpoint refused: a 2-DOF helicopter takes pitch/yaw references (a step file), not positions");
      refuse();
      return true;
    case CommandEvent::follow:
      event("follow refused: a 2-DOF helicopter does not follow position references");
      refuse();
      return true;
    case CommandEvent::land:
      if (mode_ == Mode::disarmed || is_failsafe(mode_)) {
        event("stop refused: vehicle is %s", mode_name(mode_));
        refuse();
        return true;
      }
      heli_ramp_down(now_ns, Mode::failsafe_land, "stop requested");
      return true;
    case CommandEvent::disarm:
    case CommandEvent::reset_stats: return false;  // as for every vehicle
  }
  return false;
}

void FlightCore::heli_ramp_down(int64_t now_ns, Mode mode, const char* why) {
  if (mode_ == Mode::failsafe || mode_ == Mode::failsafe_land) return;
  // From the voltages last applied (the last good output), so that the ramp starts without a jump.
  ramp_from_v_ = {last_output_.count >= 2 ? last_output_.values[0] : 0.0, last_output_.count >= 2 ? last_output_.values[1] : 0.0};
  for (double& v : ramp_from_v_)
    if (!std::isfinite(v)) v = kSafeVoltage_v;
  mode_ = mode;
  failsafe_start_ns_ = now_ns;
  event("%s%s: ramping the motor voltages to %.0f V over %.1f s, then disarming", mode == Mode::failsafe ? "failsafe: " : "",
        why, kSafeVoltage_v, cfg_.failsafe_descent_s);
}

mission::Reference FlightCore::heli_reference(int64_t now_ns) const {
  mission::Reference r;
  r.position_m = est_.position_m;  // the pivot: no position to track
  if (mode_ == Mode::mission && steps_) {
    const double t = seconds(now_ns - mission_start_ns_);
    const mission::AttitudeStep s = steps_->at(t);
    r.pitch_rad = s.pitch_rad;
    r.yaw_rad = s.yaw_rad;
    r.phase = 0;
    const auto& all = steps_->steps();
    for (size_t i = 0; i < all.size(); ++i)
      if (all[i].t_s <= t) r.phase = static_cast<int>(i);
    r.finished = t >= steps_->duration_s();
    return r;
  }
  r.pitch_rad = hold_pitch_;
  r.yaw_rad = hold_yaw_;
  return r;
}

void FlightCore::to_volts(const flight_plugin_output& out, CycleOutput& o) const {
  o.count = 2;
  for (int i = 0; i < 2; ++i) {
    const double v = out.values[i], lim = vehicle_.heli.voltage_max_v[static_cast<size_t>(i)];
    o.rotor_speed_radps[static_cast<size_t>(i)] = std::isfinite(v) ? std::clamp(v, -lim, lim) : kSafeVoltage_v;
  }
}

CycleOutput FlightCore::heli_cycle(int64_t now_ns, bool est_ok, CycleOutput& o) {
  if (autostart_steps_ && est_ok && mode_ == Mode::disarmed && now_ns >= arm_not_before_ns_) {
    CommandEvent start;
    start.kind = CommandEvent::start_mission;
    start.attitude_steps = autostart_steps_;
    autostart_steps_ = nullptr;
    apply(start, now_ns);
  }
  if (mode_ != Mode::disarmed && !est_ok) heli_ramp_down(now_ns, Mode::failsafe, "estimate stale or invalid");
  if (mode_ != Mode::disarmed && est_ok && mocap_stale(now_ns)) heli_ramp_down(now_ns, Mode::failsafe, "mocap lost");

  o.reference = heli_reference(now_ns);
  if (mode_ == Mode::disarmed) {
    last_step_ns_ = 0;
    switch_.idle(now_ns);
    o.count = 2;  // 0 V, disarmed
    return o;
  }
  o.armed = true;
  if (mode_ == Mode::failsafe || mode_ == Mode::failsafe_land) {
    const double t = seconds(now_ns - failsafe_start_ns_);
    if (t >= cfg_.failsafe_descent_s) {
      disarm(mode_ == Mode::failsafe ? "failsafe ramp down complete" : "stopped: ramp down complete");
      o.armed = false;
      o.count = 2;
      return o;
    }
    switch_.idle(now_ns);
    const double w = cfg_.failsafe_descent_s > 0.0 ? 1.0 - t / cfg_.failsafe_descent_s : 0.0;
    flight_plugin_output out{};
    out.count = 2;
    for (int i = 0; i < 2; ++i) out.values[i] = kSafeVoltage_v + w * (ramp_from_v_[static_cast<size_t>(i)] - kSafeVoltage_v);
    to_volts(out, o);
    return o;
  }
  if (mode_ == Mode::mission && o.reference.finished) {
    // The end of the step file: hold its last reference.
    hold_pitch_ = o.reference.pitch_rad;
    hold_yaw_ = o.reference.yaw_rad;
    mode_ = Mode::position;
    mission_complete_ = true;
    event("step file complete: holding pitch %.3f rad, yaw %.3f rad", hold_pitch_, hold_yaw_);
    o.reference = heli_reference(now_ns);
  }
  if (mode_ == Mode::mission) last_phase_ = o.reference.phase;

  if (!switch_.active()) {
    switch_.idle(now_ns);
    o.count = 2;
    return o;
  }
  const flight_plugin_input in = make_input(now_ns, o.reference, false);
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  int32_t rc = FLIGHT_PLUGIN_ERROR;
  if (plugins_dead() || !PluginGuard::run([&] { rc = switch_.step(in, last_output_, out, now_ns); })) {
    if (!plugins_dead()) plugin_crashed(now_ns, "step()", PluginGuard::last_cause());
    to_volts(last_output_, o);
    return o;
  }
  last_input_ = in;
  stepped_ = true;
  last_step_ns_ = now_ns;
  bool finite = out.count == 2u;
  for (uint32_t i = 0; finite && i < out.count; ++i) finite = std::isfinite(out.values[i]);
  if (rc == FLIGHT_PLUGIN_ERROR || !finite) {
    ++counters_.plugin_errors;
    out = last_output_;  // hold the last good voltages for at most a few cycles
    if (++consecutive_plugin_errors_ >= kMaxPluginErrors) {
      heli_ramp_down(now_ns, Mode::failsafe, "controller output unusable");
      to_volts(out, o);
      return o;
    }
  } else {
    consecutive_plugin_errors_ = 0;
    if (rc == FLIGHT_PLUGIN_SATURATED) ++counters_.saturated;
    last_output_ = out;
  }
  to_volts(out, o);
  if (o.rotor_speed_radps[0] != out.values[0] || o.rotor_speed_radps[1] != out.values[1]) ++counters_.saturated;
  if (switch_.switched_this_cycle()) {
    // The bump a switch puts on the motors: the largest voltage change from the cycle before, as
    // a fraction of that motor's limit.
    double worst = 0.0;
    for (size_t i = 0; i < 2; ++i)
      worst = std::max(worst, std::abs(o.rotor_speed_radps[i] - prev_rotor_radps_[i]) / vehicle_.heli.voltage_max_v[i]);
    switch_.set_output_step(worst);
  }
  prev_rotor_radps_ = o.rotor_speed_radps;
  return o;
}

}  // namespace flight::daemon
