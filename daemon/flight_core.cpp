#include "flight_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "plugin_guard.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {

namespace {
double seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }
constexpr double kGroundBand_m = 0.05;    // estimate this close to the arming height: on the ground
constexpr double kTouchdownSpeed_mps = 0.2;
constexpr double kTouchdownHold_s = 0.5;  // on the ground this long while landing: disarm
constexpr double kFailsafeThrustRatio = 0.85;  // of hover thrust, for the blind descent
constexpr int kMaxPluginErrors = 5;             // consecutive unusable outputs: fallback
constexpr double kMaxGroundSpeed_mps = 20.0;    // a ground reference faster than this is refused
}  // namespace

bool setpoint_acceptable(const std::array<double, 3>& p, double yaw) {
  return std::isfinite(yaw) && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::abs(p[0]) <= 1000 &&
         std::abs(p[1]) <= 1000 && p[2] >= 0 && p[2] <= 500;
}

std::string check_setpoint(const std::array<double, 3>& p, double yaw) {
  if (!std::isfinite(yaw) || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    return "setpoint refused: non-finite value";
  if (std::abs(p[0]) > 1000 || std::abs(p[1]) > 1000 || p[2] < 0 || p[2] > 500)
    return "setpoint refused: outside |x|,|y| <= 1000 m, 0 <= z <= 500 m";
  return {};
}

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::disarmed: return "disarmed";
    case Mode::armed_idle: return "armed_idle";
    case Mode::position: return "position";
    case Mode::mission: return "mission";
    case Mode::failsafe: return "failsafe";
    case Mode::follow: return "follow";
    case Mode::mocap_hold: return "mocap_lost_hold";
    case Mode::setpoint_hover: return "setpoint_lost_hover";
    case Mode::setpoint_extrapolate: return "setpoint_lost_extrapolate";
    case Mode::failsafe_land: return "failsafe_land";
    case Mode::fallback: return "fallback";
  }
  return "?";
}

bool is_failsafe(Mode m) {
  return m == Mode::failsafe || m == Mode::mocap_hold || m == Mode::failsafe_land || m == Mode::fallback;
}

FlightCore::FlightCore(const model::VehicleModel& vehicle, const CoreConfig& cfg)
    : vehicle_(vehicle),
      // The helicopter has no mixer: its plugin outputs motor voltages (a default multirotor
      // stands in so that the member is valid, and is never used).
      mixer_(vehicle.kind == model::VehicleKind::heli2dof ? model::VehicleModel{} : vehicle),
      cfg_(cfg),
      heli_(vehicle.kind == model::VehicleKind::heli2dof),
      fallback_(vehicle) {
  if (!heli_) reach_ = wrench_reach(vehicle);
}

void FlightCore::set_plugin(const LoadedPlugin* plugin) {
  switch_.set_initial(plugin);
  output_kind_ = plugin ? plugin->entry().output_kind : FLIGHT_OUTPUT_THRUST_TORQUE;
}

bool FlightCore::prepare_mission_swap(size_t index, const LoadedPlugin* p, const SwapPolicy& policy) {
  if (index >= prepared_.size() || prepared_[index].plugin) return false;
  prepared_[index] = {p, policy};
  return true;
}

void FlightCore::event(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(event_.text, sizeof(event_.text), fmt, ap);
  va_end(ap);
  ++event_.seq;
  recent_[event_.seq % kRecentEvents] = event_;
  // The answer to the request being applied: kept apart from the event stream, where an
  // unrelated event of the same cycle (an estimate rejected) could be newer.
  if (in_apply_) result_.text = event_;
}

bool FlightCore::plausible(const Estimate& e) {
  for (double v : e.position_m)
    if (!std::isfinite(v) || std::abs(v) > 1e4) return false;
  for (double v : e.velocity_mps)
    if (!std::isfinite(v) || std::abs(v) > 100.0) return false;
  for (double v : e.angular_velocity_radps)
    if (!std::isfinite(v) || std::abs(v) > 100.0) return false;
  double n = 0.0;
  for (double v : e.attitude_q) {
    if (!std::isfinite(v)) return false;
    n += v * v;
  }
  return std::abs(n - 1.0) < 0.05;
}

bool FlightCore::estimate_ok(int64_t now_ns) const {
  return have_estimate_ && seconds(now_ns - last_good_ns_) <= cfg_.estimate_timeout_s;
}

bool FlightCore::ground_ok(int64_t now_ns) const {
  return have_ground_ && seconds(now_ns - ground_.stamp_ns) <= cfg_.setpoint_timeout_s;
}

void FlightCore::take_ground(int64_t now_ns, const GroundSetpoint& g) {
  char buf[96];
  bool ok = setpoint_acceptable(g.position_m, g.yaw_rad) && seconds(g.stamp_ns - now_ns) <= cfg_.setpoint_timeout_s &&
            !fence_breach(cfg_.envelope, g.position_m, buf, sizeof buf);
  for (double v : g.velocity_mps) ok = ok && std::isfinite(v) && std::abs(v) <= kMaxGroundSpeed_mps;
  if (!ok) {
    ++counters_.ground_rejected;
    if (counters_.ground_rejected == 1 || (counters_.ground_rejected & 1023) == 0)
      event("ground setpoint rejected (non-finite, outside the volume, too fast or from the future), %llu so far",
            static_cast<unsigned long long>(counters_.ground_rejected));
    return;
  }
  // Over a link that reorders, an older sample may arrive after a newer one: it is no news.
  if (have_ground_ && g.stamp_ns <= ground_.stamp_ns) return;
  ground_ = g;
  have_ground_ = true;
}

bool FlightCore::mocap_stale(int64_t now_ns) const {
  if (!(cfg_.mocap_timeout_s > 0.0) || !mocap_seen_) return false;
  return est_.mocap_sample_stamp_ns <= 0 || seconds(now_ns - est_.mocap_sample_stamp_ns) > cfg_.mocap_timeout_s;
}

void FlightCore::start_failsafe_landing(int64_t now_ns) {
  mode_ = Mode::failsafe_land;
  landing_ = true;
  landing_start_ns_ = now_ns;
  touchdown_since_ns_ = -1;
}

bool FlightCore::enter_follow(int64_t now_ns) {
  if (!ground_ok(now_ns)) {
    event("follow refused: no fresh ground setpoint");
    return false;
  }
  mode_ = Mode::follow;
  landing_ = false;
  event("following the ground setpoint stream");
  return true;
}

void FlightCore::supervise_mocap(int64_t now_ns) {
  const bool flying = mode_ == Mode::position || mode_ == Mode::mission || mode_ == Mode::follow ||
                      mode_ == Mode::setpoint_hover || mode_ == Mode::setpoint_extrapolate;
  if (mocap_stale(now_ns)) {
    const double age = est_.mocap_sample_stamp_ns > 0 ? seconds(now_ns - est_.mocap_sample_stamp_ns) : -1.0;
    if (flying && landing_) {
      // Already on its way down: carry on, it is the shortest way to the ground.
      mode_ = Mode::failsafe_land;
      event("mocap lost (newest sample %.2f s old) while landing: landing continues on the IMU", age);
    } else if (flying) {
      resume_mode_ = mode_;
      resume_hold_ = hold_;
      resume_yaw_ = hold_yaw_;
      if (mode_ == Mode::follow || mode_ == Mode::setpoint_extrapolate) hold_yaw_ = ground_.yaw_rad;
      hold_ = est_.position_m;
      mocap_lost_ns_ = now_ns;
      mode_ = Mode::mocap_hold;
      event("mocap lost (newest sample %.2f s old): holding position on the IMU for %.1f s", age, cfg_.mocap_hold_s);
    } else if (mode_ == Mode::mocap_hold && seconds(now_ns - mocap_lost_ns_) >= cfg_.mocap_hold_s) {
      start_failsafe_landing(now_ns);
      event("mocap lost for %.1f s: landing", seconds(now_ns - mocap_lost_ns_));
    }
    return;
  }
  if (mode_ != Mode::mocap_hold) return;
  const double lost_s = seconds(now_ns - mocap_lost_ns_);
  mode_ = resume_mode_;
  hold_ = resume_hold_;
  hold_yaw_ = resume_yaw_;
  // The mission pauses during a hold, so that it resumes where it was, not with a jump.
  if (mode_ == Mode::mission) mission_start_ns_ += now_ns - mocap_lost_ns_;
  event("mocap back after %.2f s: resuming %s", lost_s, mode_name(mode_));
}

void FlightCore::supervise_setpoint_link(int64_t now_ns) {
  const bool link_ok = ground_ok(now_ns);
  if (mode_ == Mode::follow && !link_ok) {
    setpoint_lost_ns_ = now_ns;
    const double age = seconds(now_ns - ground_.stamp_ns);
    if (cfg_.setpoint_loss == SetpointLoss::hold_last) {
      mode_ = Mode::setpoint_extrapolate;
      event("setpoint link lost (newest %.2f s old): extrapolating the last reference (hold_last)", age);
    } else {
      hold_ = est_.position_m;
      hold_yaw_ = ground_.yaw_rad;
      mode_ = Mode::setpoint_hover;
      event("setpoint link lost (newest %.2f s old): hovering at %.1f %.1f %.1f", age, hold_[0], hold_[1], hold_[2]);
    }
  } else if ((mode_ == Mode::setpoint_hover || mode_ == Mode::setpoint_extrapolate) && link_ok) {
    event("setpoint link back after %.2f s: following", seconds(now_ns - setpoint_lost_ns_));
    mode_ = Mode::follow;
  } else if (mode_ == Mode::setpoint_hover && seconds(now_ns - setpoint_lost_ns_) >= cfg_.setpoint_land_after_s) {
    start_failsafe_landing(now_ns);
    event("setpoint link lost for %.1f s: landing", seconds(now_ns - setpoint_lost_ns_));
  }
}

void FlightCore::disarm(const char* why) {
  if (mode_ != Mode::disarmed) event("disarmed: %s", why);
  mode_ = Mode::disarmed;
  landing_ = false;
  touchdown_since_ns_ = -1;
}

void FlightCore::enter_failsafe(int64_t now_ns, const char* why) {
  if (mode_ == Mode::failsafe) return;
  event("failsafe: %s", why);
  mode_ = Mode::failsafe;
  failsafe_start_ns_ = now_ns;
  landing_ = true;
  landing_start_ns_ = now_ns;
  hold_ = est_.position_m;
}

void FlightCore::enter_fallback(int64_t now_ns, const char* why) {
  if (mode_ == Mode::fallback || mode_ == Mode::failsafe || mode_ == Mode::disarmed) return;
  // Back inside the fence (half a metre in from its walls), at rest, heading held; then down.
  hold_ = clamp_into_fence(cfg_.envelope, est_.position_m, 0.5);
  hold_yaw_ = control_yaw();
  landing_ = false;
  touchdown_since_ns_ = -1;
  fallback_start_ns_ = now_ns;
  last_fallback_step_ns_ = 0;
  fallback_.reset();
  mode_ = Mode::fallback;
  ++counters_.fallbacks;
  event("fallback: %s; holding at %.1f %.1f %.1f, then landing", why, hold_[0], hold_[1], hold_[2]);
}

void FlightCore::start_flight(const std::array<double, 3>& origin_m) {
  origin_ = origin_m;
  hold_ = origin_;
  hold_yaw_ = 0.0;
  mission_complete_ = false;
  landing_ = false;
  touchdown_since_ns_ = -1;
  consecutive_plugin_errors_ = 0;
  unreachable_cycles_ = 0;
  spread_since_ns_ = -1;
  slow_steps_ = 0;
}

void FlightCore::resume(int64_t now_ns) {
  resume_pending_ = false;
  autostart_ = nullptr;
  const double height = est_.position_m[2] - resume_origin_[2];
  const double vz = est_.velocity_mps[2];
  if (height < kGroundBand_m && std::abs(vz) < kTouchdownSpeed_mps) {
    event("resume: on the ground (%.2f m above the previous arming point), staying disarmed", height);
    return;
  }
  // The same fresh start as an arming, without the plugins' reset(): none of them flies now.
  start_flight(resume_origin_);
  mode_ = Mode::position;  // enter_fallback takes over from a flying mode only
  event("resume: the vehicle is in the air, %.2f m above the previous arming point at %.2f m/s", height, vz);
  enter_fallback(now_ns, "resumed after a restart in flight");
}

double FlightCore::control_yaw() const {
  const auto& q = est_.attitude_q;  // w x y z
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

bool FlightCore::supervise_envelope(int64_t now_ns) {
  const auto& env = cfg_.envelope;
  char buf[80], why[96];
  if (const char* breach = fence_breach(env, est_.position_m, buf, sizeof buf)) {
    std::snprintf(why, sizeof why, "geofence breached (%s)", breach);
    enter_fallback(now_ns, why);
    return true;
  }
  const auto& q = est_.attitude_q;
  const double cos_tilt = std::clamp(1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]), -1.0, 1.0);
  const double tilt = std::acos(cos_tilt);
  if (tilt > env.max_tilt_rad) {
    std::snprintf(why, sizeof why, "tilt %.0f deg over the envelope's %.0f", tilt * 180 / M_PI, env.max_tilt_rad * 180 / M_PI);
    enter_fallback(now_ns, why);
    return true;
  }
  const auto& v = est_.velocity_mps;
  const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (speed > env.max_speed_mps) {
    std::snprintf(why, sizeof why, "speed %.1f m/s over the envelope's %.1f", speed, env.max_speed_mps);
    enter_fallback(now_ns, why);
    return true;
  }
  if (cfg_.watchdog_on && overruns_in_a_row_ >= cfg_.watchdog.max_overruns) {
    std::snprintf(why, sizeof why, "watchdog: %d cycles late in a row", overruns_in_a_row_);
    enter_fallback(now_ns, why);
    return true;
  }
  return false;
}

bool FlightCore::judge_output(int64_t now_ns, const flight_plugin_output& out, const CycleOutput& o) {
  const auto& env = cfg_.envelope;
  // How far past the rotors' reach the plugin asked, in its own output kind.
  double ratio = 0.0;
  if (output_kind_ == FLIGHT_OUTPUT_THRUST_TORQUE) {
    ratio = std::max(0.0, -out.values[0]) / reach_[0];  // a negative thrust is no less absurd
    for (size_t i = 0; i < 4; ++i) ratio = std::max(ratio, std::abs(out.values[i]) / reach_[i]);
  } else {
    const double top = vehicle_.rotor_speed_max_radps;
    const double full = output_kind_ == FLIGHT_OUTPUT_ROTOR_SPEED_SQUARED ? top * top : top;
    for (uint32_t i = 0; i < out.count; ++i) ratio = std::max(ratio, std::abs(out.values[i]) / full);
  }
  unreachable_cycles_ = ratio > env.max_output_ratio ? unreachable_cycles_ + 1 : 0;
  char why[96];
  if (unreachable_cycles_ >= env.max_unreachable_cycles) {
    std::snprintf(why, sizeof why, "controller asks %.3g times what the rotors can give, %d cycles in a row", ratio,
                  unreachable_cycles_);
    enter_fallback(now_ns, why);
    return true;
  }
  const double lo = vehicle_.rotor_speed_min_radps, hi = vehicle_.rotor_speed_max_radps;
  double w_min = hi, w_max = lo;
  for (int i = 0; i < o.count; ++i) {
    w_min = std::min(w_min, o.rotor_speed_radps[i]);
    w_max = std::max(w_max, o.rotor_speed_radps[i]);
  }
  const double spread = hi > lo ? (w_max - w_min) / (hi - lo) : 0.0;
  if (spread <= env.max_rotor_spread) {
    spread_since_ns_ = -1;
    return false;
  }
  if (spread_since_ns_ < 0) spread_since_ns_ = now_ns;
  if (seconds(now_ns - spread_since_ns_) >= env.rotor_spread_s) {
    std::snprintf(why, sizeof why, "rotor speeds %.0f%% of their range apart for %.2f s", 100 * spread,
                  seconds(now_ns - spread_since_ns_));
    enter_fallback(now_ns, why);
    return true;
  }
  return false;
}

void FlightCore::fallback_output(int64_t now_ns, const mission::Reference& ref, CycleOutput& o) {
  const double dt = clamped_dt(now_ns, last_fallback_step_ns_);
  last_fallback_step_ns_ = now_ns;
  const auto& q = est_.attitude_q;
  const auto w = fallback_.step(Eigen::Vector3d(est_.position_m.data()), Eigen::Vector3d(est_.velocity_mps.data()),
                                Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(est_.angular_velocity_radps.data()),
                                Eigen::Vector3d(ref.position_m.data()), Eigen::Vector3d(ref.velocity_mps.data()), ref.yaw_rad, dt);
  flight_plugin_output out{};
  out.count = 4;
  for (size_t i = 0; i < 4; ++i) out.values[i] = w[i];
  to_rotors(out, FLIGHT_OUTPUT_THRUST_TORQUE, o);
}

void FlightCore::plugin_crashed(int64_t now_ns, const char* where, int cause) {
  ++counters_.plugin_crashes;
  char why[96];
  std::snprintf(why, sizeof why, "controller crashed in %s (%s)", where, PluginGuard::cause_name(cause));
  if (heli_) {
    heli_ramp_down(now_ns, Mode::failsafe, why);
    return;
  }
  if (mode_ == Mode::disarmed) {
    event("%s while disarmed; arming is refused until flightd restarts", why);
    return;
  }
  if (mode_ == Mode::failsafe) return;  // already descending blind: no estimate to fly on
  if (mode_ == Mode::fallback) {
    event("%s; the fallback flies on", why);
    return;
  }
  enter_fallback(now_ns, why);
}

bool FlightCore::arming_refused(int64_t now_ns) {
  if (!switch_.active()) event("arming refused: no controller loaded");
  else if (plugins_dead()) event("arming refused: a controller crashed in this flightd; restart it");
  else if (now_ns < arm_not_before_ns_)
    event("arming refused: flightd is still listening for another controller of this vehicle (%.1f s)",
          seconds(arm_not_before_ns_ - now_ns));
  else if (!estimate_ok(now_ns)) event("arming refused: no valid estimate");
  else return false;
  return true;
}

double FlightCore::clamped_dt(int64_t now_ns, int64_t last_ns) const {
  // dt from stamps, clamped (PX4's rate controller does the same): a late cycle must not make
  // an integrator jump, a duplicated stamp must not divide by zero.
  const double dt = last_ns > 0 ? seconds(now_ns - last_ns) : cfg_.period_s;
  return std::clamp(dt, 0.2 * cfg_.period_s, 5.0 * cfg_.period_s);
}

const char* command_code_name(CommandCode c) {
  switch (c) {
    case CommandCode::done: return "done";
    case CommandCode::already: return "already";
    case CommandCode::refused: return "refused";
    case CommandCode::crashed: return "crashed";
  }
  return "?";
}

void FlightCore::apply(const CommandEvent& ev, int64_t now_ns) {
  result_ = CommandResult{};
  result_.id = ev.id;
  result_.ok = true;
  result_.code = CommandCode::done;
  in_apply_ = true;
  apply_command(ev, now_ns);
  in_apply_ = false;
}

void FlightCore::apply_command(const CommandEvent& ev, int64_t now_ns) {
  if (heli_ && heli_command(ev, now_ns)) return;
  switch (ev.kind) {
    case CommandEvent::arm:
    case CommandEvent::start_mission:
      if (arming_refused(now_ns)) {
        refuse();
        return;
      }
      if (mode_ == Mode::disarmed) {
        start_flight(est_.position_m);
        // A swap made on the ground flies its shadow run on the controller before it: both fresh.
        const bool ok = PluginGuard::run([&] {
          if (const LoadedPlugin* p = switch_.active()) p->entry().reset(p->instance());
          if (const LoadedPlugin* p = switch_.previous()) p->entry().reset(p->instance());
        });
        if (!ok) {
          ++counters_.plugin_crashes;
          event("arming refused: the controller crashed in reset() (%s); restart flightd",
                PluginGuard::cause_name(PluginGuard::last_cause()));
          refuse(CommandCode::crashed);
          return;
        }
        mode_ = Mode::armed_idle;
        event("armed");
      } else if (ev.kind == CommandEvent::arm) {
        event("already armed (%s)", mode_name(mode_));  // so a repeated request still gets an answer
        result_.code = CommandCode::already;
      }
      if (ev.kind == CommandEvent::start_mission && is_failsafe(mode_)) {
        event("mission refused: vehicle is %s", mode_name(mode_));
        refuse();
        return;
      }
      if (ev.kind == CommandEvent::start_mission && ev.mission) {
        // Its absolute points were checked when it was loaded; the whole path is checked here,
        // from where the vehicle really is (a takeoff climbs from it, a circle passes through it).
        if (char buf[192]; !heli_ && mission_outside_fence(*ev.mission, cfg_.envelope, origin_, buf, sizeof buf)) {
          event("mission refused: it leaves the geofence %s", buf);
          refuse();
          return;
        }
        mission_ = ev.mission;
        mission_start_ns_ = now_ns;
        last_phase_ = -1;
        pending_swap_item_ = -1;
        mode_ = Mode::mission;
        event("mission '%s' started", mission_->name().c_str());
      }
      break;
    case CommandEvent::disarm:
      if (mode_ == Mode::disarmed) result_.code = CommandCode::already;
      disarm("requested");
      break;
    case CommandEvent::setpoint:
      if (mode_ == Mode::disarmed || is_failsafe(mode_)) {
        event("setpoint refused: vehicle is %s", mode_name(mode_));
        refuse();
        return;
      }
      if (char buf[96]; fence_breach(cfg_.envelope, ev.position_m, buf, sizeof buf)) {
        event("setpoint refused: outside the geofence (%s)", buf);
        refuse();
        return;
      }
      hold_ = ev.position_m;
      hold_yaw_ = ev.yaw_rad;
      landing_ = false;
      mode_ = Mode::position;
      break;
    case CommandEvent::reset_stats: break;  // the loop's statistics, not the core's state
    case CommandEvent::follow:
      if (mode_ == Mode::disarmed || mode_ == Mode::armed_idle || is_failsafe(mode_)) {
        event("follow refused: vehicle is %s", mode_name(mode_));
        refuse();
        return;
      }
      if (!enter_follow(now_ns)) refuse();
      break;
    case CommandEvent::land:
      if (mode_ == Mode::disarmed || is_failsafe(mode_)) {
        event("land refused: vehicle is %s", mode_name(mode_));
        refuse();
        return;
      }
      hold_ = est_.position_m;
      mode_ = Mode::position;
      landing_ = true;
      landing_start_ns_ = now_ns;
      event("landing");
      break;
  }
}

mission::Reference FlightCore::reference(int64_t now_ns) const {
  mission::Reference r;
  if (mode_ == Mode::mission && mission_) {
    r = mission_->reference(seconds(now_ns - mission_start_ns_), origin_);
    return r;
  }
  if (mode_ == Mode::follow || mode_ == Mode::setpoint_extrapolate) {
    // The reference where it is now, not where it was when sent: its velocity over its age.
    const double age = std::max(0.0, seconds(now_ns - ground_.stamp_ns));
    for (int i = 0; i < 3; ++i) {
      r.position_m[i] = ground_.position_m[i] + ground_.velocity_mps[i] * age;
      r.velocity_mps[i] = ground_.velocity_mps[i];
    }
    r.yaw_rad = ground_.yaw_rad;
    return r;
  }
  r.position_m = hold_;
  r.yaw_rad = hold_yaw_;
  if (landing_) {
    // Descend from where the landing began, at a constant rate, to below the ground. On the IMU
    // alone the estimate's height drifts (down, in our flights, by most of a metre within
    // seconds): the reference then goes on down further, so that the drift cannot hold the
    // vehicle up in the air until the landing's time bound disarms it.
    const double floor = origin_[2] - (mode_ == Mode::failsafe_land && mocap_stale(now_ns) ? 2.0 : 0.3);
    const double z = hold_[2] - cfg_.landing_descent_mps * seconds(now_ns - landing_start_ns_);
    r.position_m[2] = std::max(z, floor);
    r.velocity_mps[2] = z > floor ? -cfg_.landing_descent_mps : 0.0;
    r.landing = true;
  }
  return r;
}

flight_plugin_input FlightCore::make_input(int64_t now_ns, const mission::Reference& ref, bool on_ground) const {
  flight_plugin_input in{};
  in.struct_size = sizeof(in);
  in.flags = FLIGHT_INPUT_ARMED | (on_ground ? FLIGHT_INPUT_ON_GROUND : 0u);
  in.stamp_ns = now_ns;
  in.dt_s = clamped_dt(now_ns, last_step_ns_);
  for (int i = 0; i < 3; ++i) {
    in.position_m[i] = est_.position_m[i];
    in.velocity_mps[i] = est_.velocity_mps[i];
    in.angular_velocity_radps[i] = est_.angular_velocity_radps[i];
    in.ref_position_m[i] = ref.position_m[i];
    in.ref_velocity_mps[i] = ref.velocity_mps[i];
    in.ref_acceleration_mps2[i] = ref.acceleration_mps2[i];
  }
  for (int i = 0; i < 4; ++i) in.attitude_q[i] = est_.attitude_q[i];
  in.ref_yaw_rad = ref.yaw_rad;
  in.ref_pitch_rad = ref.pitch_rad;
  return in;
}

void FlightCore::idle(CycleOutput& o) const {
  o.count = vehicle_.rotor_count;
  for (int i = 0; i < o.count; ++i) o.rotor_speed_radps[i] = vehicle_.rotor_speed_min_radps;
}

void FlightCore::to_rotors(const flight_plugin_output& out, int32_t kind, CycleOutput& o) const {
  o.count = vehicle_.rotor_count;
  const double lo = vehicle_.rotor_speed_min_radps, hi = vehicle_.rotor_speed_max_radps;
  switch (kind) {
    case FLIGHT_OUTPUT_THRUST_TORQUE:
      mixer_.mix(Eigen::Vector4d(out.values[0], out.values[1], out.values[2], out.values[3]), o.rotor_speed_radps.data());
      break;
    case FLIGHT_OUTPUT_ROTOR_SPEED_SQUARED:
      for (int i = 0; i < o.count; ++i) o.rotor_speed_radps[i] = std::clamp(std::sqrt(std::max(0.0, out.values[i])), lo, hi);
      break;
    default:
      for (int i = 0; i < o.count; ++i) o.rotor_speed_radps[i] = std::clamp(out.values[i], lo, hi);
      break;
  }
}

CycleOutput FlightCore::cycle(int64_t now_ns, const Estimate* fresh, const GroundSetpoint* ground) {
  ++counters_.cycles;
  stepped_ = false;
  CycleOutput o;
  if (fresh) {
    // Freshness is judged by the estimate's own stamp, not by its arrival: an estimator that keeps
    // republishing an old state must not keep the vehicle flying on it.
    const bool newer = !have_estimate_ || fresh->stamp_ns > est_.stamp_ns;
    const bool recent = seconds(now_ns - fresh->stamp_ns) <= cfg_.estimate_timeout_s &&
                        seconds(fresh->stamp_ns - now_ns) <= cfg_.estimate_timeout_s;
    if (plausible(*fresh) && (fresh->flags & kEstimateValid) && newer && recent) {
      est_ = *fresh;
      have_estimate_ = true;
      last_good_ns_ = fresh->stamp_ns;
      o.used_estimate = true;
      if (fresh->mocap_sample_stamp_ns > 0) mocap_seen_ = true;
    } else {
      ++counters_.estimate_rejected;
      if (counters_.estimate_rejected == 1 || (counters_.estimate_rejected & 1023) == 0)
        event("estimate rejected (non-finite, not valid, implausible, stale or repeated), %llu so far",
              static_cast<unsigned long long>(counters_.estimate_rejected));
    }
  }
  if (ground && !heli_) take_ground(now_ns, *ground);
  const bool est_ok = estimate_ok(now_ns);
  if (heli_) return heli_cycle(now_ns, est_ok, o);
  if (resume_pending_ && est_ok && mode_ == Mode::disarmed) resume(now_ns);
  if (autostart_ && est_ok && mode_ == Mode::disarmed && now_ns >= arm_not_before_ns_) {
    CommandEvent start;
    start.kind = CommandEvent::start_mission;
    start.mission = autostart_;
    autostart_ = nullptr;
    apply(start, now_ns);
  }
  if (mode_ != Mode::disarmed && mode_ != Mode::failsafe && !est_ok) enter_failsafe(now_ns, "estimate stale or invalid");
  if (mode_ != Mode::disarmed && mode_ != Mode::failsafe) {
    supervise_mocap(now_ns);
    supervise_setpoint_link(now_ns);
  }

  if (mode_ == Mode::fallback && !landing_) {
    // Down once it holds: near the hold point and slow, after at least fallback_hold_s. A breach
    // at speed may need longer to come back inside; four times the hold bounds that.
    const double held_s = seconds(now_ns - fallback_start_ns_);
    double off = 0.0, speed = 0.0;
    for (size_t i = 0; i < 3; ++i) {
      off += (est_.position_m[i] - hold_[i]) * (est_.position_m[i] - hold_[i]);
      speed += est_.velocity_mps[i] * est_.velocity_mps[i];
    }
    const bool settled = off < 0.3 * 0.3 && speed < 0.3 * 0.3;
    if (held_s >= cfg_.envelope.fallback_hold_s && (settled || held_s >= 4.0 * cfg_.envelope.fallback_hold_s)) {
      landing_ = true;
      landing_start_ns_ = now_ns;
      hold_[2] = est_.position_m[2];  // the descent starts from its height, with no jump
      event("fallback: held %.1f s, landing", held_s);
    }
  }
  o.reference = reference(now_ns);
  if (mode_ == Mode::mission && o.reference.phase != last_phase_) {
    // A mission item that swaps the controller: its instance was prepared before the mission.
    last_phase_ = o.reference.phase;
    const auto i = static_cast<size_t>(o.reference.phase);
    if (o.reference.phase >= 0 && i < prepared_.size() && prepared_[i].plugin && i < mission_->items().size()) {
      const auto& item = mission_->items()[i];
      pending_swap_item_ = o.reference.phase;
      pending_swap_ns_ = mission_start_ns_ + static_cast<int64_t>((item.start_s + item.swap_after_s) * 1e9);
    }
  }
  if (pending_swap_item_ >= 0 && now_ns >= pending_swap_ns_) {
    auto& slot = prepared_[static_cast<size_t>(pending_swap_item_)];
    switch_.offer(slot.plugin, slot.policy, mission_swap_id_++);
    slot.plugin = nullptr;
    pending_swap_item_ = -1;
  }
  if (mode_ == Mode::disarmed) {
    last_step_ns_ = 0;
    switch_.idle(now_ns);
    return o;
  }
  o.armed = true;

  if (mode_ == Mode::failsafe && (!est_ok || consecutive_plugin_errors_ >= kMaxPluginErrors)) {
    // Blind: no attitude to hold, so level torques and a thrust below hover, then motors off.
    if (seconds(now_ns - failsafe_start_ns_) >= cfg_.failsafe_descent_s) {
      disarm("failsafe descent time elapsed");
      o.armed = false;
      return o;
    }
    switch_.idle(now_ns);
    flight_plugin_output out{};
    out.count = 4;
    out.values[0] = kFailsafeThrustRatio * vehicle_.mass_kg * vehicle_.gravity_mps2;
    to_rotors(out, FLIGHT_OUTPUT_THRUST_TORQUE, o);
    return o;
  }

  const double height = est_.position_m[2] - origin_[2];
  const bool near_ground = height < kGroundBand_m && std::abs(est_.velocity_mps[2]) < kTouchdownSpeed_mps;
  const bool ref_on_ground = o.reference.position_m[2] - origin_[2] < kGroundBand_m;
  const bool on_ground = near_ground && ref_on_ground;

  if (mode_ == Mode::failsafe_land || (mode_ == Mode::fallback && landing_)) {
    // Without mocap the estimate's height drifts, and touch-down may never be seen in it: the
    // landing is bounded in time like the blind descent (the time the reference takes to reach
    // the ground, plus descent_s).
    const double to_ground_s = std::max(0.0, hold_[2] - origin_[2]) / cfg_.landing_descent_mps;
    if (seconds(now_ns - landing_start_ns_) >= to_ground_s + cfg_.failsafe_descent_s) {
      event("disarmed: failsafe landing time elapsed (estimate %.2f m above the arming point)", height);
      mode_ = Mode::disarmed;
      landing_ = false;
      touchdown_since_ns_ = -1;
      o.armed = false;
      return o;
    }
  }
  // Touch-down while landing (the mission's land item, a land request, or failsafe): disarm.
  if ((o.reference.landing || landing_) && near_ground && ref_on_ground) {
    if (touchdown_since_ns_ < 0) touchdown_since_ns_ = now_ns;
    if (seconds(now_ns - touchdown_since_ns_) >= kTouchdownHold_s) {
      if (mode_ == Mode::mission) mission_complete_ = true;
      disarm(mode_ == Mode::fallback                                     ? "landed after fallback"
             : mode_ == Mode::failsafe || mode_ == Mode::failsafe_land ? "landed after failsafe"
                                                                       : "landed");
      o.armed = false;
      return o;
    }
  } else {
    touchdown_since_ns_ = -1;
  }
  if (mode_ == Mode::mission && o.reference.finished && !o.reference.landing) {
    // A mission that does not end with a landing leaves the vehicle holding its last point.
    mode_ = Mode::position;
    hold_ = o.reference.position_m;
    mission_complete_ = true;
    if (cfg_.follow_after_mission && enter_follow(now_ns)) o.reference = reference(now_ns);
  }

  // The envelope holds in the air whoever flies; on the ground there is nothing to breach.
  if (mode_ != Mode::fallback && mode_ != Mode::failsafe && !on_ground) (void)supervise_envelope(now_ns);
  if (mode_ == Mode::fallback) {
    if (!plugins_dead()) switch_.idle(now_ns);
    if (on_ground) idle(o);
    else fallback_output(now_ns, o.reference, o);
    prev_rotor_radps_ = o.rotor_speed_radps;
    return o;
  }

  if (plugins_dead()) {
    // A plugin crashed earlier (in a blind descent, say, that an estimate came back to): none
    // is called again in this process.
    if (on_ground) idle(o);
    else fallback_output(now_ns, o.reference, o);
    return o;
  }
  if (!switch_.active()) {
    switch_.idle(now_ns);
    idle(o);
    return o;
  }
  const flight_plugin_input in = make_input(now_ns, o.reference, on_ground);
  flight_plugin_output out{};
  out.struct_size = sizeof(out);
  const int64_t step_start = step_clock_ ? step_clock_() : 0;
  int32_t rc = FLIGHT_PLUGIN_ERROR;
  if (!PluginGuard::run([&] { rc = switch_.step(in, last_output_, out, now_ns); })) {
    plugin_crashed(now_ns, "step()", PluginGuard::last_cause());
    o.reference = reference(now_ns);
    if (on_ground) idle(o);
    else fallback_output(now_ns, o.reference, o);
    return o;
  }
  if (step_clock_ && cfg_.watchdog_on) {
    const int64_t took = step_clock_() - step_start;
    slow_steps_ = static_cast<double>(took) > cfg_.watchdog.step_budget * cfg_.period_s * 1e9 ? slow_steps_ + 1 : 0;
    if (slow_steps_ >= cfg_.watchdog.max_slow_steps) {
      char why[96];
      std::snprintf(why, sizeof why, "watchdog: step() took %.2f ms, over its %.2f ms budget %d times in a row",
                    static_cast<double>(took) * 1e-6, cfg_.watchdog.step_budget * cfg_.period_s * 1e3, slow_steps_);
      enter_fallback(now_ns, why);
    }
  }
  last_input_ = in;
  stepped_ = true;
  last_step_ns_ = now_ns;
  // The output must have exactly the values its kind needs, all finite: to_rotors reads that many.
  const uint32_t expected = output_kind_ == FLIGHT_OUTPUT_THRUST_TORQUE ? 4u : static_cast<uint32_t>(vehicle_.rotor_count);
  bool finite = out.count == expected;
  for (uint32_t i = 0; finite && i < out.count; ++i) finite = std::isfinite(out.values[i]);
  if (rc == FLIGHT_PLUGIN_ERROR || !finite) {
    ++counters_.plugin_errors;
    // The estimate is good (else this would be the blind failsafe): flightd's own controller can
    // land the vehicle better than a blind descent.
    if (++consecutive_plugin_errors_ >= kMaxPluginErrors) enter_fallback(now_ns, "controller output unusable");
    out = last_output_;  // hold the last good output for at most a few cycles
  } else {
    consecutive_plugin_errors_ = 0;
    if (rc == FLIGHT_PLUGIN_SATURATED) ++counters_.saturated;
    last_output_ = out;
  }
  if (on_ground) {
    // Armed on the ground with the reference on the ground: spin at idle, do not hop.
    idle(o);
    return o;
  }
  bool taken_over = mode_ == Mode::fallback;
  if (!taken_over) {
    to_rotors(out, output_kind_, o);
    taken_over = judge_output(now_ns, out, o);
  }
  if (taken_over) {
    // Taken over in this cycle: the fallback flies it already, toward its hold.
    o.reference = reference(now_ns);
    fallback_output(now_ns, o.reference, o);
    prev_rotor_radps_ = o.rotor_speed_radps;
    return o;
  }
  if (switch_.switched_this_cycle()) {
    // The bump a switch puts on the actuators: the largest change of one rotor's thrust from
    // the cycle before, as a fraction of a rotor's share of the hover thrust.
    const double hover_each = vehicle_.mass_kg * vehicle_.gravity_mps2 / vehicle_.rotor_count;
    double worst = 0.0;
    for (int i = 0; i < o.count; ++i) {
      const double now_t = vehicle_.k_thrust * o.rotor_speed_radps[i] * o.rotor_speed_radps[i];
      const double before = vehicle_.k_thrust * prev_rotor_radps_[i] * prev_rotor_radps_[i];
      worst = std::max(worst, std::abs(now_t - before) / hover_each);
    }
    switch_.set_output_step(worst);
  }
  prev_rotor_radps_ = o.rotor_speed_radps;
  return o;
}

}  // namespace flight::daemon
