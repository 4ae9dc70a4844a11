// flight-sim: the simulated plant. Integrates the nonlinear multirotor (lib/model/rigid_body.hpp),
// or with --plant heli2dof seed 002's 2-DOF helicopter (lib/model/heli2dof.hpp), with RK4 at the
// physics rate and publishes what sensors and tools see at the step rate (sim_plant.hpp).
//
// Subscriptions: flight/actuator_command (ActuatorCommand)
// Publications:  flight/imu_sample (ImuSample), flight/plant_truth (PlantTruth),
//                flight/motor_feedback (MotorFeedback)
//
// With --esc-can IFACE the rotors are driven the way a vehicle's are: simulated DroneCAN ESCs
// (simulated_escs.hpp) on that CAN bus take RawCommand from flight-motors and answer with ESC
// Status, and flight-motors, not the simulator, publishes MotorFeedback. Real time only.
//
// Lockstep: the simulator owns time. It publishes step k (stamped k * step period), waits for the
// ActuatorCommand that answers step k, then integrates to k + 1. Real time: it integrates on a
// CLOCK_MONOTONIC timer with the newest command, and stops the rotors when commands stop coming
// (what an ESC does on a command timeout).
//
// Fault injection for tests: FLIGHT_SIM_DROP_COMMAND_OF_STEP=K (lockstep) throws away the first
// command that answers step K, as if Fast DDS had lost it, so that step K is sent again.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <mutex>
#include <random>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "flight/dds/lockstep.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/model/rigid_body.hpp"
#include "sim_plant.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/can/udp_bus.hpp"
#include "flight/rt/rt_thread.hpp"
#include "simulated_escs.hpp"

namespace fm = flight::msg;
using flight::model::kMaxRotors;

namespace {

// Lockstep: how long a step's command may take before the step is sent again.
constexpr std::chrono::milliseconds kResendAfter{500};
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

struct Command {
  bool armed = false;
  std::array<double, kMaxRotors> rotor{};
};

// The command array carries rotor speeds for a multirotor and motor voltages for the helicopter.
Command from_msg(const fm::ActuatorCommand& m, int actuators) {
  Command c;
  c.armed = m.armed();
  for (int i = 0; i < actuators && i < kMaxRotors; ++i) c.rotor[i] = m.armed() ? m.rotor_speed_radps()[i] : 0.0;
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-sim: simulated multirotor plant"};
  std::string model_path, plant_kind = "multirotor", disturbance_path;
  bool lockstep = false;
  double physics_hz = 1000.0, step_hz = 500.0, duration_s = 0.0, gyro_noise = 0.002, accel_noise = 0.02;
  double command_timeout_s = 0.2, step_timeout_s = 10.0;
  uint64_t seed = 1;
  int domain = 0, wait_truth_readers = 1;
  std::array<double, 3> start{0, 0, 0};
  app.add_option("--model", model_path, "vehicle model file (deploy/models)")->required();
  app.add_option("--plant", plant_kind, "multirotor, or heli2dof (seed 002; the model file is then a heli2dof one)")
      ->check(CLI::IsMember({"multirotor", "heli2dof"}));
  app.add_option("--disturbance", disturbance_path,
                 "heli2dof: a pitch/yaw reference file whose torque pulses the physics applies");
  app.add_flag("--lockstep", lockstep, "simulator owns time: wait for each step's command");
  app.add_option("--physics-rate", physics_hz, "RK4 integration rate, Hz");
  app.add_option("--step-rate", step_hz, "publication rate (one lockstep step), Hz; divides the physics rate");
  app.add_option("--duration", duration_s, "stop after this much simulated time, s (0: run until stopped)");
  app.add_option("--gyro-noise", gyro_noise, "gyro white noise std, rad/s");
  app.add_option("--accel-noise", accel_noise, "accelerometer white noise std, m/s^2");
  app.add_option("--seed", seed, "random seed of the sensor noise");
  app.add_option("--start", start, "initial position x y z, m")->expected(3);
  app.add_option("--command-timeout", command_timeout_s, "real time: stop rotors after this long without a command, s");
  app.add_option("--step-timeout", step_timeout_s, "lockstep: give up when a step's command takes longer (wall), s");
  app.add_option("--wait-truth-readers", wait_truth_readers, "lockstep: PlantTruth readers to wait for before step 0");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  std::string esc_can;
  std::vector<int> esc_nodes;
  double esc_status_hz = 100.0;
  app.add_option("--esc-can", esc_can, "drive the rotors through simulated DroneCAN ESCs on this CAN interface (vcan0, or udp:PORT)");
  app.add_option("--esc-node-ids", esc_nodes, "node IDs of the simulated ESCs, one per rotor (default 20, 21, ...)");
  app.add_option("--esc-status-rate", esc_status_hz, "ESC Status rate of each simulated ESC, Hz")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-sim [%l] %v");

  std::unique_ptr<flight::sim::SimPlant> plant;
  double rotor_k_drag = 0, rotor_speed_max = 0;  // multirotor: what the simulated ESCs need
  flight::mission::AttitudeSteps disturbance;
  const Eigen::Vector3d start_v(start[0], start[1], start[2]);
  if (plant_kind == "heli2dof") {
    flight::model::Heli2DofModel heli;
    if (auto err = flight::model::load_heli2dof_model(model_path, heli); !err.empty()) {
      spdlog::error("{}", err);
      return 2;
    }
    if (!disturbance_path.empty()) {
      if (auto err = flight::mission::AttitudeSteps::load(disturbance_path, disturbance); !err.empty()) {
        spdlog::error("{}", err);
        return 2;
      }
    }
    plant = flight::sim::make_heli2dof(heli, start_v, disturbance_path.empty() ? nullptr : &disturbance);
  } else {
    flight::model::VehicleModel vehicle;
    if (auto err = flight::model::load_vehicle_model(model_path, vehicle); !err.empty()) {
      spdlog::error("{}", err);
      return 2;
    }
    if (!disturbance_path.empty()) {
      spdlog::error("--disturbance applies to --plant heli2dof only");
      return 2;
    }
    rotor_k_drag = vehicle.k_drag;
    rotor_speed_max = vehicle.rotor_speed_max_radps;
    plant = flight::sim::make_multirotor(vehicle, start_v);
  }
  const int actuators = plant->actuator_count();
  const int substeps = static_cast<int>(std::lround(physics_hz / step_hz));
  if (!(step_hz > 0) || substeps < 1 || std::abs(substeps * step_hz - physics_hz) > 1e-6 * physics_hz) {
    spdlog::error("--physics-rate ({}) must be a whole multiple of --step-rate ({})", physics_hz, step_hz);
    return 2;
  }
  if (!esc_can.empty() && lockstep) {
    spdlog::error("--esc-can runs in real time only: a RawCommand carries no step number to answer a lockstep step with");
    return 2;
  }
  if (!esc_can.empty() && plant_kind != "multirotor") {
    spdlog::error("--esc-can drives rotors: it applies to --plant multirotor only");
    return 2;
  }
  if (!esc_nodes.empty() && static_cast<int>(esc_nodes.size()) != actuators) {
    spdlog::error("--esc-node-ids: {} IDs for {} rotors", esc_nodes.size(), actuators);
    return 2;
  }
  for (int id : esc_nodes) {
    if (id < 1 || id > 127) {
      spdlog::error("--esc-node-ids: node ID {} is outside 1..127", id);
      return 2;
    }
  }
  const double h = 1.0 / physics_hz;
  const auto step_ns = static_cast<int64_t>(std::llround(1e9 / step_hz));

  std::string err;
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-sim", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  const QosKind command = lockstep ? QosKind::lockstep : QosKind::command;
  auto imu_w = participant->writer<fm::ImuSample, fm::ImuSamplePubSubType>(topic::imu_sample, stream, err);
  auto truth_w = participant->writer<fm::PlantTruth, fm::PlantTruthPubSubType>(topic::plant_truth, stream, err);
  // Through CAN, MotorFeedback is what flight-motors hears from the ESCs.
  std::unique_ptr<flight::dds::Writer<fm::MotorFeedback>> motor_w;
  if (esc_can.empty())
    motor_w = participant->writer<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(topic::motor_feedback, QosKind::sensor, err);
  flight::dds::StepMailbox<Command> mailbox;
  std::mutex latest_m;
  Command latest;
  int64_t latest_ns = 0;
  auto cmd_r = participant->reader<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(
      topic::actuator_command, command,
      [&](const fm::ActuatorCommand& m) {
        const Command c = from_msg(m, actuators);
        if (lockstep) {
          mailbox.put(m.step(), c);
        } else {
          std::lock_guard<std::mutex> l(latest_m);
          latest = c;
          latest_ns = flight::rt::monotonic_ns();
        }
      },
      err);
  if (!imu_w || !truth_w || (esc_can.empty() && !motor_w) || !cmd_r) {
    spdlog::error("{}", err);
    return 4;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // The simulated ESCs: a receiver thread feeds them frames, the step loop asks them for the
  // rotor commands and gives them the rotor speeds to report.
  std::unique_ptr<flight::can::CanPort> esc_port;
  std::unique_ptr<flight::sim::SimulatedEscs> escs;
  std::mutex esc_m;
  std::thread esc_rx;
  // Joins the receiver on every way out of main, before the port and the ESCs it uses go.
  struct Joiner {
    std::thread& t;
    ~Joiner() {
      g_stop = true;
      if (t.joinable()) t.join();
    }
  } joiner{esc_rx};
  if (!esc_can.empty()) {
    esc_port = flight::can::open_can_port(esc_can, err);
    if (!esc_port) {
      spdlog::error("--esc-can: {}", err);
      return 5;
    }
    flight::sim::SimulatedEscConfig ec;
    ec.node_ids.clear();
    for (int i = 0; i < actuators; ++i)
      ec.node_ids.push_back(static_cast<uint8_t>(esc_nodes.empty() ? 20 + i : esc_nodes[i]));
    ec.status_rate_hz = esc_status_hz;
    ec.command_timeout_s = command_timeout_s;
    ec.k_drag = rotor_k_drag;
    ec.calibration = flight::can::EscCalibration::linear(rotor_speed_max);
    escs = std::make_unique<flight::sim::SimulatedEscs>(ec, *esc_port, flight::rt::monotonic_ns());
    esc_rx = std::thread([&] {
      flight::can::CanFrame f;
      std::string rx_err;
      while (!g_stop.load()) {
        const int r = esc_port->receive(f, 50, &rx_err);
        if (r < 0) {
          spdlog::error("ESC bus: {}", rx_err);
          g_stop = true;
          break;
        }
        if (r == 1) {
          std::lock_guard<std::mutex> l(esc_m);
          escs->on_frame(f, f.stamp_ns);
        }
      }
    });
    spdlog::info("rotors through {} simulated DroneCAN ESC(s) on {}", ec.node_ids.size(), esc_can);
  }
  auto stop_escs = [&] {
    g_stop = true;
    if (esc_rx.joinable()) esc_rx.join();
  };

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gyro_n(0.0, gyro_noise), accel_n(0.0, accel_noise);

  if (lockstep) {
    spdlog::info("lockstep: waiting for the estimator, flightd and {} truth reader(s)", wait_truth_readers);
    const bool ok = flight::dds::wait_until(
        [&] { return imu_w->matched() >= 1 && truth_w->matched() >= wait_truth_readers && cmd_r->matched() >= 1; },
        std::chrono::seconds(30), &g_stop);
    if (!ok) {
      spdlog::error("lockstep: the other processes did not appear within 30 s (imu readers {}, truth readers {}, command writers {})",
                    imu_w->matched(), truth_w->matched(), cmd_r->matched());
      return 5;
    }
  }
  spdlog::info("{} at {} Hz (physics {} Hz), {}", lockstep ? "lockstep" : "real time", step_hz, physics_hz,
               plant->describe());

  const int64_t t0_wall = flight::rt::monotonic_ns();
  Command cmd;
  uint32_t seq = 0;
  bool reported_crash = false;
  uint64_t resent_steps = 0;
  uint64_t drop_command_of_step = UINT64_MAX;
  if (const char* env = std::getenv("FLIGHT_SIM_DROP_COMMAND_OF_STEP"); env && lockstep) {
    drop_command_of_step = std::strtoull(env, nullptr, 10);
    spdlog::warn("fault injection: the first command of step {} will be thrown away", drop_command_of_step);
  }
  for (uint64_t k = 0; !g_stop.load(); ++k) {
    const int64_t t_ns = lockstep ? static_cast<int64_t>(k) * step_ns : t0_wall + static_cast<int64_t>(k) * step_ns;
    if (duration_s > 0 && static_cast<double>(k) * (1.0 / step_hz) > duration_s) break;
    fm::ImuSample imu;
    imu.stamp_ns(static_cast<uint64_t>(t_ns));
    imu.sample_stamp_ns(static_cast<uint64_t>(t_ns));
    imu.seq(seq);
    imu.step(k);
    fm::PlantTruth truth;
    truth.stamp_ns(static_cast<uint64_t>(t_ns));
    truth.seq(seq);
    truth.step(k);
    fm::MotorFeedback fb;
    fb.stamp_ns(static_cast<uint64_t>(t_ns));
    fb.seq(seq);
    const flight::sim::Sensed sensed = plant->fill(truth, fb);
    for (int i = 0; i < 3; ++i) {
      imu.gyro_radps()[i] = sensed.gyro_radps[i] + gyro_n(rng);
      imu.accel_mps2()[i] = sensed.specific_force[i] + accel_n(rng);
    }
    ++seq;
    truth_w->write(truth);
    imu_w->write(imu);
    if (motor_w) motor_w->write(fb);
    if (plant->crashed() && !reported_crash) {
      reported_crash = true;
      spdlog::error("crash at t = {:.3f} s, {}", static_cast<double>(t_ns) * 1e-9, plant->where());
    }

    if (lockstep) {
      // Fast DDS can lose a reliable transient-local sample while a match is still forming, so
      // a step whose command is late is sent again (every process answers a repeated step by
      // repeating its answer) before the neighbours are declared dead.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(step_timeout_s * 1000));
      std::optional<Command> c;
      while (!g_stop.load()) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        c = mailbox.take(k, std::min(left, kResendAfter));
        if (c && k == drop_command_of_step) {
          drop_command_of_step = UINT64_MAX;
          c.reset();
          mailbox.forget(k);
          std::this_thread::sleep_for(kResendAfter);  // late, as a lost command would be
        }
        if (c) break;
        if (std::chrono::steady_clock::now() >= deadline) break;
        ++resent_steps;
        spdlog::warn("lockstep: no command for step {} after {} ms; sending the step again", k, kResendAfter.count());
        truth_w->write(truth);
        imu_w->write(imu);
      }
      if (!c) {
        if (g_stop.load()) break;
        spdlog::error("lockstep: no ActuatorCommand for step {} within {} s: flightd or the estimator is not answering",
                      k, step_timeout_s);
        return 6;
      }
      cmd = *c;
    } else if (escs) {
      flight::rt::sleep_until_ns(t_ns + step_ns);
      const int64_t now = flight::rt::monotonic_ns();
      std::array<double, flight::sim::kMaxEscs> measured{};
      for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) measured[i] = fb.rotor_speed_radps()[i];
      std::lock_guard<std::mutex> l(esc_m);
      escs->tick(now, measured);
      const auto w = escs->commanded(now);
      cmd = Command{};
      cmd.armed = escs->armed(now);
      for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) cmd.rotor[i] = w[i];
    } else {
      flight::rt::sleep_until_ns(t_ns + step_ns);
      std::lock_guard<std::mutex> l(latest_m);
      cmd = latest;
      if (flight::rt::monotonic_ns() - latest_ns > static_cast<int64_t>(command_timeout_s * 1e9)) cmd = Command{};
    }
    for (int i = 0; i < substeps; ++i) plant->step(h, cmd.rotor);
  }
  mailbox.close();
  stop_escs();
  if (escs) {
    const auto& st = escs->stats();
    const auto& rc = escs->reassembly();
    spdlog::info("simulated ESCs: {} RawCommand, {} Status and {} NodeStatus sent, {} send errors, {} frames dropped",
                 st.raw_commands, st.status_sent, st.node_status_sent, st.send_errors, rc.dropped());
  }
  spdlog::info("stopped after {} steps{}", seq, resent_steps ? fmt::format(", {} sent again", resent_steps) : std::string());
  return 0;
}
