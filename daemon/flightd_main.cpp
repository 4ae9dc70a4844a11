// flightd: the controller daemon. Loads the vehicle model and one controller plugin, runs the
// control loop (control_loop.hpp) and serves flightctl's requests on the main thread.
//
// Subscriptions: flight/state_estimate (StateEstimate), flight/control_request (ControlRequest),
//                flight/ground_setpoint (GroundSetpoint: followed in follow mode)
// Publications:  flight/actuator_command (ActuatorCommand), flight/setpoint (Setpoint),
//                flight/controller_status (ControllerStatus), flight/control_reply (ControlReply)
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <csignal>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "config.hpp"
#include "control_loop.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ControlReplyPubSubTypes.h"
#include "flight/msg/ControlRequestPubSubTypes.h"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/GroundSetpointPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "flight/rt/rt_thread.hpp"
#include "plugin_guard.hpp"
#include "plugin_loader.hpp"
#include "plugin_manager.hpp"
#include "request_server.hpp"
#include "resume_state.hpp"
#include "service_notify.hpp"
#include "status_json.hpp"

namespace fm = flight::msg;
using namespace flight::daemon;
static_assert(fm::ESTIMATE_VALID == kEstimateValid, "flight_core.hpp mirrors the IDL flag");

namespace {

std::atomic<bool> g_stop{false};

// Exit codes, so that systemd and scripts can tell a bad config from a bad plugin.
constexpr int kExitConfig = 2;
constexpr int kExitPlugin = 3;
constexpr int kExitDds = 4;
// exit() called by someone else (a plugin) while flightd runs: see on_foreign_exit.
constexpr int kExitForeign = 70;
// Another flightd controls this vehicle (it started first): this one stood down.
constexpr int kExitRival = 5;
// A plugin crashed or called exit() in flight; the fallback landed the vehicle and flightd exits
// so that its unit restarts it clean (plugin_guard.hpp).
constexpr int kExitPluginCrash = 71;

// Set once main's own work is done: an exit() before that was not flightd's.
std::atomic<bool> g_main_returned{false};

// A plugin (or a library it pulls in) that calls exit() would end flightd with whatever status it
// chose, often 0, which a service manager takes for a clean stop and does not restart
// (Restart=on-failure). Registered with atexit twice: first thing in main, so that an exit() in
// create() is caught, and again once the loop runs, so that it comes before every handler the
// DDS library registered meanwhile (handlers run last registered first, and tearing DDS down
// under running threads could hang instead of exiting).
void on_foreign_exit() {
  if (g_main_returned.load()) return;
  // From a plugin call on the control thread: back into the loop, which lands the vehicle.
  PluginGuard::on_exit_inside();
  static const char msg[] =
      "flightd [critical] exit() was called from inside flightd (a plugin?), not by flightd: exiting with status 70 "
      "so that the service manager restarts it\n";
  (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
  _exit(kExitForeign);
}

// The directory of this executable: flight-plugin-vet is installed beside flightd.
std::string self_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

template <size_t N>
void copy_text(std::array<char, N>& dst, const std::string& s) {
  dst.fill('\0');
  std::copy_n(s.begin(), std::min(s.size(), N - 1), dst.begin());
}

fm::FlightMode to_msg(Mode m) {
  switch (m) {
    case Mode::disarmed: return fm::MODE_DISARMED;
    case Mode::armed_idle: return fm::MODE_ARMED_IDLE;
    case Mode::position: return fm::MODE_POSITION;
    case Mode::mission: return fm::MODE_MISSION;
    case Mode::failsafe: return fm::MODE_FAILSAFE_DESCEND;
    case Mode::follow: return fm::MODE_FOLLOW;
    case Mode::mocap_hold: return fm::MODE_MOCAP_LOST_HOLD;
    case Mode::setpoint_hover: return fm::MODE_SETPOINT_LOST_HOVER;
    case Mode::setpoint_extrapolate: return fm::MODE_SETPOINT_LOST_EXTRAPOLATE;
    case Mode::failsafe_land: return fm::MODE_FAILSAFE_LAND;
    case Mode::fallback: return fm::MODE_FALLBACK;
  }
  return fm::MODE_DISARMED;
}

void fill_timing(fm::LoopTiming& t, const flight::rt::LatencyHistogram& h) {
  t.count(h.count());
  t.p50_us(h.quantile_us(0.5));
  t.p99_us(h.quantile_us(0.99));
  t.p999_us(h.quantile_us(0.999));
  t.max_us(h.max_us());
}

std::string read_file(const std::string& path, std::string& err) {
  std::error_code ec;
  std::ifstream f(path);
  if (!std::filesystem::is_regular_file(path, ec) || !f) {
    err = "cannot read '" + path + "': not a readable file";
    return {};
  }
  std::stringstream ss;
  ss << f.rdbuf();
  if (f.bad()) err = "cannot read '" + path + "'";
  return ss.str();
}

// Requests arrive on a DDS thread and are served one by one on the main thread.
class RequestQueue {
 public:
  void push(const fm::ControlRequest& r) {
    {
      std::lock_guard<std::mutex> l(m_);
      q_.push_back(r);
    }
    cv_.notify_one();
  }
  bool pop(fm::ControlRequest& out, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> l(m_);
    if (!cv_.wait_for(l, wait, [&] { return !q_.empty(); })) return false;
    out = q_.front();
    q_.pop_front();
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<fm::ControlRequest> q_;
};

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{"flightd: real-time multirotor controller daemon"};
  std::string config_path = "/etc/flight/flightd.yaml";
  std::string model, controller, plugin_dir, params_file, mission;
  bool lockstep = false, autostart = false, stay_up = false, follow = false;
  std::string setpoint_loss, trigger, resume_file;
  int domain = -1;
  double rate = 0.0;
  std::string log_level = "info";
  app.add_option("-c,--config", config_path, "configuration file");
  app.add_option("--model", model, "vehicle model file (overrides vehicle_model)");
  app.add_option("--controller", controller, "plugin name or path (overrides plugin.name/path)");
  app.add_option("--plugin-dir", plugin_dir, "directory plugins are loaded from (overrides plugin.dir)");
  app.add_option("--params", params_file, "plugin parameters file (YAML, overrides plugin.params)");
  app.add_option("--mission", mission, "mission file (overrides mission.file)");
  app.add_flag("--autostart", autostart, "arm and fly the mission at the first valid estimate");
  app.add_flag("--follow", follow, "follow the ground-station stream once the mission ends in the air (ground.follow_after_mission)");
  app.add_option("--setpoint-loss", setpoint_loss, "hover or hold_last (overrides failsafe.setpoint_loss)");
  app.add_flag("--lockstep", lockstep, "run one cycle per simulator step (time_mode: lockstep)");
  app.add_option("--trigger", trigger, "timer or estimate: what starts a real-time cycle (overrides trigger)");
  auto* rate_opt = app.add_option("--rate", rate, "loop rate in Hz, 10..2000 (overrides loop_rate_hz)");
  auto* domain_opt = app.add_option("--domain", domain, "DDS domain id, 0..232 (FLIGHT_DOMAIN_ID overrides both)");
  app.add_option("--resume-file", resume_file, "state kept while armed, for a restarted flightd to land the vehicle (overrides resume.state_file)");
  app.add_flag("--stay-up-on-plugin-error", stay_up, "run without a controller (disarmed) if the plugin cannot be loaded");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  CLI11_PARSE(app, argc, argv);
  // Given values are checked, never replaced: a typo must not fly a different loop rate or domain.
  if (rate_opt->count() && !(rate >= 10.0 && rate <= 2000.0)) {
    std::fprintf(stderr, "flightd: --rate must be in [10, 2000] Hz, not %g\n", rate);
    return kExitConfig;
  }
  if (domain_opt->count() && (domain < 0 || domain > 232)) {
    std::fprintf(stderr, "flightd: --domain must be in [0, 232], not %d\n", domain);
    return kExitConfig;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("flightd [%l] %v");

  DaemonConfig cfg;
  if (auto err = load_config(config_path, cfg); !err.empty()) {
    spdlog::error("{}", err);
    return kExitConfig;
  }
  if (!model.empty()) cfg.vehicle_model = model;
  if (!controller.empty()) cfg.plugin = controller;
  if (!plugin_dir.empty()) cfg.plugin_dir = plugin_dir;
  if (!mission.empty()) cfg.mission = mission;
  if (autostart) cfg.autostart = true;
  if (follow) cfg.follow_after_mission = true;
  if (!setpoint_loss.empty() && !parse_setpoint_loss(setpoint_loss, cfg.setpoint_loss)) {
    spdlog::error("--setpoint-loss must be hover or hold_last");
    return kExitConfig;
  }
  if (lockstep) cfg.time_mode = TimeMode::lockstep;
  if (!trigger.empty() && !parse_trigger(trigger, cfg.trigger)) {
    spdlog::error("--trigger must be timer or estimate");
    return kExitConfig;
  }
  if (!resume_file.empty()) cfg.resume_file = resume_file;
  if (rate_opt->count()) cfg.loop_rate_hz = rate;
  if (domain_opt->count()) cfg.domain_id = domain;
  if (!params_file.empty()) {
    std::string err;
    cfg.plugin_params_yaml = read_file(params_file, err);
    if (!err.empty()) {
      spdlog::error("{}", err);
      return kExitConfig;
    }
  }
  if (auto err = validate(cfg); !err.empty()) {
    spdlog::error("{}: {}", config_path, err);
    return kExitConfig;
  }
  flight::model::VehicleModel vehicle;
  if (auto err = flight::model::load_any_vehicle_model(cfg.vehicle_model, vehicle); !err.empty()) {
    spdlog::error("{}", err);
    return kExitConfig;
  }
  const bool heli = vehicle.kind == flight::model::VehicleKind::heli2dof;
  flight::mission::Mission autostart_mission;
  flight::mission::AttitudeSteps autostart_steps;  // a 2-DOF helicopter's "mission"
  if (!cfg.mission.empty() && heli) {
    if (auto err = flight::mission::AttitudeSteps::load(cfg.mission, autostart_steps); !err.empty()) {
      spdlog::error("{} (a heli2dof vehicle flies a pitch/yaw step file)", err);
      return kExitConfig;
    }
  } else if (!cfg.mission.empty()) {
    if (auto err = flight::mission::Mission::load(cfg.mission, autostart_mission); !err.empty()) {
      spdlog::error("{}", err);
      return kExitConfig;
    }
    if (auto err = mission_points_outside_fence(autostart_mission, cfg.envelope); !err.empty()) {
      spdlog::error("{}: {}", cfg.mission, err);
      return kExitConfig;
    }
  }

  const double period = 1.0 / cfg.loop_rate_hz;
  PluginPolicy policy{cfg.plugin_dir, cfg.require_root_owned_plugins};
  const std::string plugin_path = resolve_plugin_path(cfg.plugin, cfg.plugin_dir);
  std::string plugin_err;
  auto plugin = load_plugin(plugin_path, policy, to_abi(vehicle), cfg.plugin_params_yaml, period, plugin_err);
  if (!plugin) {
    spdlog::error("{}", plugin_err);
    if (!stay_up) return kExitPlugin;
    spdlog::warn("running without a controller: arming is refused until one is loaded");
  } else {
    spdlog::info("controller '{}' {} loaded from {}", plugin->name(), plugin->entry().version, plugin_path);
  }
  const std::string controller_name = plugin ? plugin->name() : "";

  std::string err;
  const int dom = flight::dds::domain_id(cfg.domain_id);
  flight::dds::stop_on_signals(g_stop);
  // With rt.dds_priority, every thread but the control loop's runs at that SCHED_FIFO priority in
  // real time, set before the participant so that Fast DDS's threads inherit it.
  if (cfg.time_mode == TimeMode::realtime && cfg.dds_priority > 0)
    flight::dds::run_process_in_real_time(
        {cfg.dds_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  auto participant = flight::dds::Participant::create(dom, "flightd", err);
  if (!participant) {
    spdlog::error("{}", err);
    return kExitDds;
  }
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  const QosKind stream = cfg.time_mode == TimeMode::lockstep ? QosKind::lockstep : QosKind::sensor;
  // The previous flightd may have died with the vehicle in the air (resume_state.hpp). Read
  // before the estimate reader is made: in lockstep a flightd that joins a flight in progress
  // must read the estimates from now on, not the history from the first step.
  const std::string boot_id = flight::daemon::current_boot_id();
  flight::daemon::ResumeRead resume;
  if (!cfg.resume_file.empty() && !heli) {
    resume = flight::daemon::read_resume_state(cfg.resume_file, flight::rt::monotonic_ns(), cfg.resume_max_age_s, boot_id);
    if (resume.outcome == flight::daemon::ResumeRead::Outcome::ignored) {
      spdlog::warn("resume: {}; not trusted, starting disarmed", resume.why);
      if (auto e = flight::daemon::remove_resume_state(cfg.resume_file); !e.empty()) spdlog::warn("resume: {}", e);
    }
  }
  const bool resuming = resume.outcome == flight::daemon::ResumeRead::Outcome::resume;
  const QosKind command = cfg.time_mode == TimeMode::lockstep ? QosKind::lockstep : QosKind::command;
  auto cmd_writer = participant->writer<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(topic::actuator_command, command, err);
  auto sp_writer = participant->writer<fm::Setpoint, fm::SetpointPubSubType>(topic::setpoint, stream, err);
  auto status_writer = participant->writer<fm::ControllerStatus, fm::ControllerStatusPubSubType>(topic::controller_status, QosKind::command, err);
  auto reply_writer = participant->writer<fm::ControlReply, fm::ControlReplyPubSubType>(topic::control_reply, QosKind::request, err);
  if (!cmd_writer || !sp_writer || !status_writer || !reply_writer) {
    spdlog::error("{}", err);
    return kExitDds;
  }

  // One vehicle, one controller: this flightd's identity in its status, and whether it stood down
  // because another one was there first (then it never writes a command again).
  const uint64_t instance_id = (static_cast<uint64_t>(std::random_device{}()) << 32) ^ std::random_device{}() ^
                               static_cast<uint64_t>(getpid());
  timespec wall{};
  clock_gettime(CLOCK_REALTIME, &wall);
  const uint64_t started_unix_ns = static_cast<uint64_t>(wall.tv_sec) * 1'000'000'000ull + static_cast<uint64_t>(wall.tv_nsec);
  std::atomic<bool> standing_down{false};
  // In real time, for the first second no command and no arming: long enough to hear the status
  // of a flightd already flying this vehicle, whose motors a second one's "disarmed" commands would
  // stop. (In lockstep the simulator waits for each step's command; flight-sitl refuses a second
  // flight on one domain instead.)
  const int64_t claim_until_ns = cfg.time_mode == TimeMode::realtime ? flight::rt::monotonic_ns() + 1'000'000'000 : 0;

  uint32_t cmd_seq = 0, sp_seq = 0, status_seq = 0;
  std::atomic<int64_t> last_cmd_stamp{0};
  auto sink = [&](const PublishItem& it) {
    if (standing_down.load(std::memory_order_relaxed)) return;
    if (claim_until_ns && flight::rt::monotonic_ns() < claim_until_ns) return;
    fm::ActuatorCommand c;
    c.stamp_ns(static_cast<uint64_t>(it.stamp_ns));
    last_cmd_stamp.store(it.stamp_ns, std::memory_order_relaxed);
    c.sample_stamp_ns(static_cast<uint64_t>(it.sample_stamp_ns));
    c.seq(cmd_seq++);
    c.controller_id(instance_id);
    c.step(it.step);
    c.armed(it.out.armed);
    c.count(static_cast<uint32_t>(it.out.armed ? it.out.count : vehicle.rotor_count));
    for (int i = 0; i < flight::model::kMaxRotors; ++i) c.rotor_speed_radps()[i] = it.out.armed ? it.out.rotor_speed_radps[i] : 0.0;
    cmd_writer->write(c);
    fm::Setpoint sp;
    sp.stamp_ns(static_cast<uint64_t>(it.stamp_ns));
    sp.seq(sp_seq++);
    sp.step(it.step);
    sp.phase(it.out.reference.phase);
    for (int i = 0; i < 3; ++i) {
      sp.position_m()[i] = it.out.reference.position_m[i];
      sp.velocity_mps()[i] = it.out.reference.velocity_mps[i];
      sp.acceleration_mps2()[i] = it.out.reference.acceleration_mps2[i];
    }
    sp.yaw_rad(it.out.reference.yaw_rad);
    sp_writer->write(sp);
  };
  std::unique_ptr<PluginManager> manager;  // made right after the loop; the status reads names from it
  auto make_status = [&](const LoopSnapshot& s) {
    fm::ControllerStatus st;
    st.stamp_ns(static_cast<uint64_t>(s.stamp_ns));
    st.seq(status_seq++);
    st.step(s.step);
    st.armed(s.mode != Mode::disarmed);
    st.mode(to_msg(s.mode));
    copy_text(st.controller(), manager ? manager->name_of(s.active) : controller_name);
    st.mission_phase(s.phase);
    st.mission_complete(s.mission_complete);
    st.cycles(s.core.cycles);
    st.overruns(s.overruns);
    st.estimate_rejected(s.core.estimate_rejected);
    st.plugin_errors(s.core.plugin_errors);
    fill_timing(st.wake_latency(), s.wake_latency);
    fill_timing(st.cycle_time(), s.cycle_time);
    fill_timing(st.input_age(), s.input_age);
    fill_timing(st.sensor_to_actuator(), s.sensor_to_actuator);
    fill_timing(st.mocap_transport(), s.mocap_transport);
    copy_text(st.last_event(), s.event.text);
    const SwapReport& w = s.last_swap;
    st.swap_seq(w.seq);
    st.swap_final(w.final);
    copy_text(st.swap_from(), w.from);
    copy_text(st.swap_to(), w.to);
    std::string result = swap_result_name(w.result);
    if (w.reason[0]) result += std::string(": ") + w.reason;
    copy_text(st.swap_result(), w.seq ? result : std::string());
    st.swap_output_step(w.output_step);
    st.swap_deviation_m(w.deviation_m);
    st.swap_missed_cycles(w.missed_cycles);
    st.swap_time_ns(static_cast<uint64_t>(w.switch_ns));
    st.ground_setpoint_rejected(s.core.ground_rejected);
    st.trigger_timeouts(s.trigger_timeouts);
    st.fallbacks(s.core.fallbacks);
    st.instance_id(instance_id);
    st.started_unix_ns(started_unix_ns);
    return st;
  };
  std::string last_logged_event;
  auto status_sink = [&](const LoopSnapshot& s) {
    auto st = make_status(s);
    status_writer->write(st);
    if (last_logged_event != s.event.text) {
      last_logged_event = s.event.text;
      spdlog::info("event: {}", last_logged_event);
    }
  };

  ControlLoop loop(cfg, vehicle, std::move(plugin), sink, status_sink);
  // Every event once, stamped with loop time (simulated in lockstep): the log is the record of
  // the failsafe transitions (flight-sitl reads it back).
  loop.set_event_sink([](int64_t stamp_ns, const EventText& e) {
    spdlog::info("event at {:.3f} s: {}", static_cast<double>(stamp_ns) * 1e-9, e.text);
  });
  ManagerConfig mc;
  mc.plugin_dir = cfg.plugin_dir;
  mc.require_root_owned = cfg.require_root_owned_plugins;
  mc.model_path = cfg.vehicle_model;
  mc.vet_program = (std::filesystem::path(self_dir()) / "flight-plugin-vet").string();
  mc.period_s = period;
  mc.vet_timeout_s = cfg.swap_vet_timeout_s;
  mc.policy.shadow_cycles = static_cast<int>(cfg.swap_shadow_s * cfg.loop_rate_hz);
  mc.policy.blend_cycles = static_cast<int>(cfg.swap_blend_s * cfg.loop_rate_hz);
  mc.policy.window_cycles = static_cast<int>(cfg.swap_window_s * cfg.loop_rate_hz);
  mc.policy.max_error_growth_m = cfg.swap_max_error_growth_m;
  mc.policy.step_budget_s = cfg.swap_step_budget * period;
  mc.policy.max_thrust_n = vehicle.rotor_count * vehicle.k_thrust * vehicle.rotor_speed_max_radps * vehicle.rotor_speed_max_radps;
  if (heli) {
    mc.policy.motor_voltage = true;
    mc.policy.max_voltage_v = vehicle.heli.voltage_max_v;
  }
  manager = std::make_unique<PluginManager>(mc, vehicle, loop);

  auto estimate_reader = participant->reader<fm::StateEstimate, fm::StateEstimatePubSubType>(
      topic::state_estimate, resuming && stream == QosKind::lockstep ? QosKind::lockstep_join : stream,
      [&](const fm::StateEstimate& m) {
        Estimate e;
        e.stamp_ns = static_cast<int64_t>(m.stamp_ns());
        e.sample_stamp_ns = static_cast<int64_t>(m.sample_stamp_ns());
        e.mocap_sample_stamp_ns = static_cast<int64_t>(m.mocap_sample_stamp_ns());
        e.received_ns = flight::rt::monotonic_ns();
        e.step = m.step();
        e.flags = m.flags();
        for (int i = 0; i < 3; ++i) {
          e.position_m[i] = m.position_m()[i];
          e.velocity_mps[i] = m.velocity_mps()[i];
          e.angular_velocity_radps[i] = m.angular_velocity_radps()[i];
        }
        for (int i = 0; i < 4; ++i) e.attitude_q[i] = m.attitude_q()[i];
        loop.on_estimate(e);
      },
      err);
  auto ground_reader = participant->reader<fm::GroundSetpoint, fm::GroundSetpointPubSubType>(
      topic::ground_setpoint, stream,
      [&](const fm::GroundSetpoint& m) {
        GroundSetpoint g;
        g.stamp_ns = static_cast<int64_t>(m.stamp_ns());
        g.seq = m.seq();
        g.step = m.step();
        for (int i = 0; i < 3; ++i) {
          g.position_m[i] = m.position_m()[i];
          g.velocity_mps[i] = m.velocity_mps()[i];
        }
        g.yaw_rad = m.yaw_rad();
        loop.on_ground_setpoint(g, m.valid());
      },
      err);
  // Another flightd's status on this vehicle's topics: the later of the two stands down at once
  // (its commands stop before its first cycle could be told apart from the owner's), the owner
  // says so once and flies on.
  std::atomic<bool> rival_warned{false};
  auto rival_reader = participant->reader<fm::ControllerStatus, fm::ControllerStatusPubSubType>(
      topic::controller_status, QosKind::command,
      [&](const fm::ControllerStatus& m) {
        if (m.instance_id() == instance_id || m.instance_id() == 0) return;
        const bool they_were_first = m.started_unix_ns() < started_unix_ns ||
                                     (m.started_unix_ns() == started_unix_ns && m.instance_id() < instance_id);
        const double apart_s = (static_cast<double>(started_unix_ns) - static_cast<double>(m.started_unix_ns())) * 1e-9;
        if (they_were_first) {
          if (!standing_down.exchange(true)) {
            spdlog::critical("another flightd controls this vehicle on DDS domain {} (controller '{}', {}, started {:.1f} s "
                             "before this one): standing down, no command was or will be sent by this one",
                             dom, m.controller().data(), m.armed() ? "armed" : "disarmed", apart_s);
            g_stop.store(true);
          }
        } else if (!rival_warned.exchange(true)) {
          spdlog::warn("a second flightd started on this vehicle's topics {:.1f} s after this one; it must stand down", -apart_s);
        }
      },
      err);
  RequestQueue requests;
  auto request_reader = participant->reader<fm::ControlRequest, fm::ControlRequestPubSubType>(
      topic::control_request, QosKind::request, [&](const fm::ControlRequest& r) { requests.push(r); }, err);
  if (!estimate_reader || !request_reader || !ground_reader || !rival_reader) {
    spdlog::error("{}", err);
    return kExitDds;
  }

  if (cfg.autostart && heli) {
    if (cfg.mission.empty()) {
      spdlog::error("--autostart needs a step file (--mission) for a heli2dof vehicle");
      return kExitConfig;
    }
    loop.set_autostart(&autostart_steps);
  } else if (cfg.autostart) {
    // The mission's swaps are loaded and vetted before it starts, so that in lockstep each one
    // happens at its item's simulated time whatever the vetting took in wall time.
    if (auto why = manager->prepare_mission(autostart_mission); !why.empty()) {
      spdlog::error("{}", why);
      return kExitConfig;
    }
    loop.set_autostart(&autostart_mission);
  }
  loop.set_arm_not_before(claim_until_ns);
  if (resuming) {
    const auto& st = resume.state;
    spdlog::warn("resume: the previous flightd had the vehicle armed ({} with '{}', {:.1f} s ago, armed at {:.2f} {:.2f} "
                 "{:.2f}): if it is still in the air, the fallback controller lands it",
                 st.mode, st.controller, static_cast<double>(flight::rt::monotonic_ns() - st.written_ns) * 1e-9,
                 st.origin_m[0], st.origin_m[1], st.origin_m[2]);
    loop.set_resume(st.origin_m);
  }
  flight::daemon::ResumeStateKeeper resume_keeper(cfg.resume_file, boot_id);
  loop.start();
  std::atexit(on_foreign_exit);  // again, ahead of the DDS library's handlers (on_foreign_exit)
  manager->start();
  spdlog::info("running at {} Hz in {} mode on DDS domain {}{}", cfg.loop_rate_hz,
               cfg.time_mode == TimeMode::lockstep ? "lockstep"
               : cfg.trigger == LoopTrigger::estimate ? "real-time (estimate-triggered)"
                                                      : "real-time", dom,
               participant->secure_identity().empty() ? "" : ", DDS-Security on as '" + participant->secure_identity() + "'");
  ServiceNotifier notifier({cfg.time_mode == TimeMode::realtime, 0.1, cfg.loop_rate_hz});
  notifier.ready(controller_name.empty() ? "running without a controller" : "running " + controller_name);

  uint32_t reply_seq = 0;
  std::mutex reply_m;  // swap replies come from the manager's thread
  auto reply = [&](const fm::ControlRequest& r, bool ok, const std::string& msg) {
    std::lock_guard<std::mutex> l(reply_m);
    fm::ControlReply rep;
    rep.stamp_ns(static_cast<uint64_t>(flight::rt::monotonic_ns()));
    rep.seq(reply_seq++);
    rep.request_id(r.request_id());
    rep.client_id(r.client_id());
    rep.ok(ok);
    rep.message(msg);
    reply_writer->write(rep);
  };
  RequestServer requests_server(loop, *manager, cfg, heli, reply,
                                [&](const LoopSnapshot& s) { return status_to_json(make_status(s)); });

  fm::ControlRequest r;
  // Lockstep: a loop that has not stepped once after 5 s says whether anyone writes estimates,
  // so that a stalled start names the link that did not form.
  const int64_t started_ns = flight::rt::monotonic_ns();
  bool reported_no_step = cfg.time_mode != TimeMode::lockstep;
  int64_t dead_and_down_since = -1;
  bool plugins_dead = false;
  while (!g_stop.load()) {
    const auto hb = loop.snapshot();
    if (hb.core.plugin_crashes > 0 && hb.mode == Mode::disarmed) {
      // A plugin crashed and the vehicle is down: half a second for the last status and events
      // to go out, then exit for a clean restart.
      if (dead_and_down_since < 0) dead_and_down_since = flight::rt::monotonic_ns();
      if (flight::rt::monotonic_ns() - dead_and_down_since > 500'000'000) {
        spdlog::critical("a controller plugin crashed in this flightd (event: {}); the vehicle is on the ground: exiting "
                         "with status {} so that the service manager restarts flightd", hb.event.text, kExitPluginCrash);
        plugins_dead = true;
        break;
      }
    }
    notifier.tick({hb.core.cycles, hb.overruns}, flight::rt::monotonic_ns());
    if (!cfg.resume_file.empty() && !heli) {
      const std::string active = manager ? manager->name_of(hb.active) : controller_name;
      if (auto e = resume_keeper.update(hb.mode != Mode::disarmed, hb.origin_m, mode_name(hb.mode), active, flight::rt::monotonic_ns());
          !e.empty())
        spdlog::warn("resume: {} (a restart in flight would not land the vehicle)", e);
    }
    if (!reported_no_step && hb.core.cycles == 0 && flight::rt::monotonic_ns() - started_ns > 5'000'000'000) {
      reported_no_step = true;
      spdlog::warn("lockstep: no step in 5 s (state-estimate writers matched {}, command readers matched {})",
                   estimate_reader->matched(), cmd_writer->matched());
    }
    if (!requests.pop(r, std::chrono::milliseconds(100))) continue;
    requests_server.serve(r);
  }
  spdlog::info("stopping");
  notifier.stopping("stopping");
  plugins_dead = plugins_dead || loop.snapshot().core.plugin_crashes > 0;
  // After a crash no plugin code runs again: the manager would destroy its instances.
  if (!plugins_dead) manager->stop();
  participant->close(estimate_reader);
  participant->close(ground_reader);
  loop.stop();
  // Last word to the motors: stop. Stamped on the flight's clock: in lockstep that is simulated
  // time, the last cycle's (a CLOCK_MONOTONIC stamp among simulated ones would throw a
  // recording's time axis hours ahead).
  fm::ActuatorCommand c;
  c.stamp_ns(static_cast<uint64_t>(cfg.time_mode == TimeMode::lockstep ? last_cmd_stamp.load() : flight::rt::monotonic_ns()));
  c.armed(false);
  c.controller_id(instance_id);
  c.count(static_cast<uint32_t>(vehicle.rotor_count));
  // Not when it stood down: the motors are the other flightd's, and this would stop them.
  if (standing_down.load()) return kExitRival;
  cmd_writer->write(c);
  if (plugins_dead) {
    // Without the destructors: they would call into the library that crashed.
    participant.reset();  // its writers' drain: the last commands and status reach their readers
    spdlog::default_logger()->flush();
    std::fflush(nullptr);
    _exit(kExitPluginCrash);
  }
  return 0;
}

int main(int argc, char** argv) {
  PluginGuard::install();
  std::atexit(on_foreign_exit);
  const int rc = run(argc, argv);
  g_main_returned.store(true);
  return rc;
}
