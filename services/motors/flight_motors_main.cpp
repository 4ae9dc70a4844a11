// flight-motors: the motor driver. flightd's ActuatorCommand becomes one DroneCAN
// uavcan.equipment.esc.RawCommand on the CAN bus per command; the ESCs' Status comes back as
// MotorFeedback. The safety rules (disarm, command timeout, bad values, silent ESCs) are in
// motor_driver.hpp; this file wires the driver to Fast DDS and a SocketCAN socket.
//
// Subscriptions: flight/actuator_command (ActuatorCommand)
// Publications:  flight/motor_feedback (MotorFeedback)
// CAN (raw SocketCAN, 29-bit IDs): sends RawCommand (1030) and NodeStatus (341); receives
// esc.Status (1034) and NodeStatus.
//
// --lockstep (flight-sitl --can --lockstep): the simulator owns time. flight-motors then sends
// exactly one RawCommand per simulator step (a repeated step is not sent again) and nothing else
// on that type, takes its clock from the ActuatorCommand stamps (simulated time: NodeStatus, the
// ESCs' liveness and the command timeout follow it), and sends no last zero command when it
// stops: the simulated ESCs count RawCommand transfers to know which step each answers
// (motor_driver.hpp, services/sim/raw_command_steps.hpp).
//
// Exit codes: 0 stopped, 2 bad configuration, 4 DDS failure, 5 CAN bus unavailable or lost.
#include <atomic>
#include <csignal>
#include <fstream>
#include <mutex>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include "flight/can/udp_bus.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight/dds/command_owner.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/rt/rt_thread.hpp"
#include "motor_driver.hpp"

namespace fm = flight::msg;
using flight::motors::MotorDriver;

namespace {
std::atomic<bool> g_stop{false};

// calibration: [[rotor speed rad/s, raw], ...] in a YAML file.
std::string load_calibration(const std::string& path, flight::can::EscCalibration& out) {
  try {
    const YAML::Node doc = YAML::LoadFile(path);
    const YAML::Node pts = doc["calibration"];
    if (!pts || !pts.IsSequence()) return path + ": no 'calibration' list of [rotor speed rad/s, raw] pairs";
    std::vector<std::pair<double, double>> v;
    for (const auto& p : pts) {
      if (!p.IsSequence() || p.size() != 2) return path + ": each calibration point is a [rotor speed, raw] pair";
      v.emplace_back(p[0].as<double>(), p[1].as<double>());
    }
    if (auto e = flight::can::EscCalibration::from_points(std::move(v), out); !e.empty()) return path + ": " + e;
    return "";
  } catch (const std::exception& e) {
    return path + ": " + e.what();
  }
}

nlohmann::json stats_json(const MotorDriver& d, const flight::can::PortCounters& port) {
  const auto& s = d.stats();
  const auto& r = d.reassembly();
  nlohmann::json escs = nlohmann::json::array();
  for (int i = 0; i < d.config().esc_count; ++i) {
    const auto& e = d.escs()[i];
    escs.push_back({{"index", i}, {"node_id", e.node_id}, {"seen", e.seen}, {"online", e.online},
                    {"rotor_speed_radps", e.rotor_speed_radps}, {"voltage_v", e.voltage_v},
                    {"current_a", e.current_a}, {"error_count", e.error_count}});
  }
  return {{"commands", s.commands}, {"raw_commands_sent", s.raw_commands_sent},
          {"zero_commands_sent", s.zero_commands_sent}, {"send_errors", s.send_errors},
          {"clamped", s.clamped}, {"non_finite", s.non_finite}, {"timeouts", s.timeouts},
          {"status_received", s.status_received}, {"status_rejected", s.status_rejected},
          {"node_status_received", s.node_status_received}, {"faults", d.faults()},
          {"frames_received", r.frames}, {"frames_dropped", r.dropped()}, {"bad_crc", r.bad_crc},
          {"steps", s.steps}, {"repeated_steps", s.repeated_steps}, {"skipped_steps", s.skipped_steps},
          {"port_sent", port.sent}, {"port_send_errors", port.send_errors}, {"escs", escs}};
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-motors: ActuatorCommand to DroneCAN ESCs over SocketCAN"};
  std::string interface = "can0", model_path, calibration_path, stats_path;
  int node_id = 100, priority = 8, domain = 0;
  double command_timeout_s = 0.1, status_timeout_s = 0.5, tick_s = 0.005;
  bool lockstep = false;
  app.add_option("--interface", interface, "CAN interface, or udp:PORT for the loopback bus of a machine without CAN")->capture_default_str();
  app.add_option("--model", model_path, "vehicle model file: rotor count and, without --calibration, the speed for raw 8191")->required();
  app.add_option("--calibration", calibration_path, "YAML file with 'calibration: [[rotor speed rad/s, raw], ...]'");
  app.add_option("--node-id", node_id, "this node's DroneCAN node ID (1..127)")->capture_default_str();
  app.add_option("--priority", priority, "RawCommand transfer priority (0 highest .. 31)")->capture_default_str();
  app.add_option("--command-timeout", command_timeout_s,
                 "stop every ESC after this long without an ActuatorCommand, s (lockstep: a gap this long in simulated "
                 "time between commands is reported; the simulator stops a flight whose step goes unanswered)")
      ->capture_default_str();
  app.add_flag("--lockstep", lockstep,
               "the simulator owns time: one RawCommand per simulator step and nothing else on that type, simulated "
               "time from the ActuatorCommand stamps");
  app.add_option("--status-timeout", status_timeout_s, "report an ESC silent after this long without its Status, s")->capture_default_str();
  app.add_option("--stats-json", stats_path, "write the driver's counters here when stopping");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-motors [%l] %v");

  flight::model::VehicleModel vehicle;
  if (auto e = flight::model::load_vehicle_model(model_path, vehicle); !e.empty()) {
    spdlog::error("{}", e);
    return 2;
  }
  flight::motors::MotorDriverConfig cfg;
  if (node_id < 1 || node_id > 127 || priority < 0 || priority > 31 || !(command_timeout_s > 0) || !(status_timeout_s > 0)) {
    spdlog::error("--node-id must be 1..127, --priority 0..31, the timeouts positive");
    return 2;
  }
  cfg.node_id = static_cast<uint8_t>(node_id);
  cfg.priority = static_cast<uint8_t>(priority);
  cfg.esc_count = vehicle.rotor_count;
  cfg.command_timeout_s = command_timeout_s;
  cfg.status_timeout_s = status_timeout_s;
  cfg.lockstep = lockstep;
  cfg.calibration = flight::can::EscCalibration::linear(vehicle.rotor_speed_max_radps);
  if (!calibration_path.empty()) {
    if (auto e = load_calibration(calibration_path, cfg.calibration); !e.empty()) {
      spdlog::error("{}", e);
      return 2;
    }
  }

  std::string err;
  auto port = flight::can::open_can_port(interface, err);
  if (!port) {
    spdlog::error("{}", err);
    return 5;
  }
  flight::dds::stop_on_signals(g_stop);
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-motors", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  if (!participant->secure_identity().empty())
    spdlog::info("DDS-Security on as '{}': only permitted writers reach the ESCs", participant->secure_identity());
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  std::mutex m;
  flight::dds::CommandOwner owner;  // guarded by m
  // Lockstep: the newest ActuatorCommand's stamp is the clock (simulated time starts at 0).
  int64_t sim_now = 0;
  auto now_ns = [&] { return lockstep ? sim_now : flight::rt::monotonic_ns(); };
  MotorDriver driver(cfg, *port, lockstep ? 0 : flight::rt::monotonic_ns());
  auto fb_w = participant->writer<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(topic::motor_feedback, QosKind::sensor, err);
  auto cmd_r = participant->reader<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(
      topic::actuator_command, lockstep ? QosKind::lockstep : QosKind::command,
      [&](const fm::ActuatorCommand& a) {
        {
          std::lock_guard<std::mutex> l(m);
          // One controller drives the ESCs (flight/dds/command_owner.hpp).
          if (!owner.accept(a.controller_id(), static_cast<int64_t>(a.stamp_ns()), flight::rt::monotonic_ns())) {
            if (owner.rejected() == 1 || (owner.rejected() & 4095) == 0)
              spdlog::warn("commands of a second controller ({:#x}) ignored: {:#x} owns the ESCs ({} ignored so far)",
                           a.controller_id(), owner.owner(), owner.rejected());
            return;
          }
        }
        flight::motors::MotorCommand c;
        c.armed = a.armed();
        c.count = static_cast<int>(std::min<uint32_t>(a.count(), flight::motors::kMaxMotors));
        for (int i = 0; i < flight::motors::kMaxMotors; ++i) c.rotor_speed_radps[i] = a.rotor_speed_radps()[i];
        std::lock_guard<std::mutex> l(m);
        if (!lockstep) {
          driver.on_command(c, flight::rt::monotonic_ns());
          return;
        }
        const auto stamp = static_cast<int64_t>(a.stamp_ns());
        if (driver.on_step_command(c, a.step(), stamp)) sim_now = std::max(sim_now, stamp);
      },
      err);
  if (!fb_w || !cmd_r) {
    spdlog::error("{}", err);
    return 4;
  }
  spdlog::info("{} ESC(s) on {} as node {}, raw 8191 = {:.0f} rad/s, command timeout {:.0f} ms{}", cfg.esc_count,
               interface, node_id, cfg.calibration.max_speed(), command_timeout_s * 1e3,
               lockstep ? " of simulated time (lockstep: one RawCommand per step)" : "");

  int rc = 0;
  uint32_t seq = 0;
  uint64_t last_status_count = 0;
  int64_t next_tick = flight::rt::monotonic_ns();
  while (!g_stop.load()) {
    flight::can::CanFrame f;
    const int r = port->receive(f, 2, &err);
    if (r < 0) {
      spdlog::error("CAN bus lost: {}", err);
      rc = 5;
      break;
    }
    std::lock_guard<std::mutex> l(m);
    const int64_t now = now_ns();
    if (r == 1) driver.on_frame(f, lockstep ? now : f.stamp_ns);
    // Ticks on the wall clock in both modes (how often to look); what is due is the driver's
    // judgement on the clock it is given.
    const int64_t wall = flight::rt::monotonic_ns();
    if (wall < next_tick) continue;
    next_tick = wall + static_cast<int64_t>(tick_s * 1e9);
    driver.tick(now);
    if (const std::string changes = driver.take_fault_changes(); !changes.empty()) {
      if (driver.faults()) spdlog::warn("{}", changes); else spdlog::info("{}", changes);
    }
    if (driver.stats().status_received == last_status_count) continue;
    last_status_count = driver.stats().status_received;
    fm::MotorFeedback fb;
    fb.stamp_ns(static_cast<uint64_t>(now));
    fb.seq(seq++);
    fb.count(static_cast<uint32_t>(cfg.esc_count));
    for (int i = 0; i < cfg.esc_count; ++i) {
      const auto& e = driver.escs()[i];
      fb.rotor_speed_radps()[i] = e.rotor_speed_radps;
      fb.voltage_v()[i] = e.voltage_v;
      fb.current_a()[i] = e.current_a;
      fb.error_count()[i] = e.error_count;
    }
    fb.fault_flags(driver.faults());
    fb.online_mask(driver.online_mask());
    fb_w->write(fb);
  }
  // No command is taken after the loop: the counters below are the whole story.
  participant->close(cmd_r);
  // Leaving: the motors stop now rather than at the ESCs' own timeout. Not in lockstep: there a
  // RawCommand that answers no step would be taken for the next step's answer, and simulated
  // motors do not turn while the simulator waits.
  if (!lockstep) {
    std::lock_guard<std::mutex> l(m);
    driver.on_command(flight::motors::MotorCommand{}, flight::rt::monotonic_ns());
  }
  const auto& s = driver.stats();
  spdlog::info("stopped: {} commands, {} RawCommand sent ({} zero), {} clamped, {} non-finite, {} timeouts, "
               "{} Status, {} frames dropped, {} send errors",
               s.commands, s.raw_commands_sent + s.zero_commands_sent, s.zero_commands_sent, s.clamped, s.non_finite,
               s.timeouts, s.status_received, driver.reassembly().dropped(), s.send_errors);
  if (lockstep)
    spdlog::info("lockstep: {} steps answered with one RawCommand each, {} repeated steps not sent again, {} steps never "
                 "seen", s.steps, s.repeated_steps, s.skipped_steps);
  if (!stats_path.empty()) {
    std::ofstream(stats_path) << stats_json(driver, port->counters()).dump(2) << "\n";
  }
  return rc;
}
