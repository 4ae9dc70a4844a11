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
// Status, and flight-motors, not the simulator, publishes MotorFeedback. In lockstep a step k
// advances only when both the ActuatorCommand of step k has come on DDS and its RawCommand (the
// (k+1)-th transfer, raw_command_steps.hpp) has reached the ESCs; the rotors then follow the
// RawCommand's values (the CAN path, quantisation included), the DDS command only confirming
// that the two answer the same step. Status and NodeStatus follow simulated time.
//
// Lockstep: the simulator owns time. It publishes step k (stamped k * step period), waits for the
// ActuatorCommand that answers step k, then integrates to k + 1. Real time: it integrates on a
// CLOCK_MONOTONIC timer with the newest command, and stops the rotors when commands stop coming
// (what an ESC does on a command timeout).
//
// Several vehicles (--vehicles N, N > 1): the simulator is the world of a formation. It keeps N
// plants, vehicle i in namespace "v<i>" (topics.hpp) starting at --start + i * --spacing along y,
// and one lockstep step waits for the ActuatorCommand of every vehicle, so that all share one
// clock. Each vehicle's sensors have their own noise (seed + i; vehicle 0 draws what a single
// vehicle draws). Vehicles do not touch each other in the physics: flight-sitl measures how close
// they came.
//
// Fault injection for tests: FLIGHT_SIM_DROP_COMMAND_OF_STEP=K (lockstep) throws away the first
// command that answers step K, as if Fast DDS had lost it, so that step K is sent again.
// FLIGHT_SIM_DROP_RAW_COMMAND=K (lockstep, --esc-can) throws away the RawCommand answering step
// K, as if its frame had been lost on the bus. FLIGHT_SIM_STALL_FIRST_START=MARKER and
// FLIGHT_SIM_HANG_FIRST_START=MARKER spoil the first start (the one that finds no MARKER file):
// the first reports it as stalled, the second hangs silently before its participant.
//
// Exit codes: 0 done, 2 bad arguments, 4 DDS, 5 CAN bus; lockstep: 6 a step mid-flight went
// unanswered (the message names what was missing), 7 (kExitStartStalled) the flight never got
// going, 8 the CAN path broke the pairing of RawCommands with steps (a lost or foreign transfer,
// or values that do not answer the step).
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <random>
#include <thread>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "flight/dds/lockstep.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/model/rigid_body.hpp"
#include "sim_plant.hpp"
#include "flight/dds/command_owner.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/can/udp_bus.hpp"
#include "flight/rt/histogram.hpp"
#include "flight/rt/rt_thread.hpp"
#include "raw_command_steps.hpp"
#include "simulated_escs.hpp"

namespace fm = flight::msg;
using flight::model::kMaxRotors;

namespace {

// Lockstep: how long a step's command may take before the step is sent again.
constexpr std::chrono::milliseconds kResendAfter{500};
std::atomic<bool> g_stop{false};

// Lockstep through CAN: the pairing of RawCommands with steps broke.
constexpr int kExitCanPairingBroken = 8;

struct Command {
  bool armed = false;
  int count = 0;
  std::array<double, kMaxRotors> rotor{};
};

// The command array carries rotor speeds for a multirotor and motor voltages for the helicopter.
Command from_msg(const fm::ActuatorCommand& m, int actuators) {
  Command c;
  c.armed = m.armed();
  c.count = static_cast<int>(m.count());
  for (int i = 0; i < actuators && i < kMaxRotors; ++i) c.rotor[i] = m.armed() ? m.rotor_speed_radps()[i] : 0.0;
  return c;
}

// What the simulated ESCs make of a RawCommand: the rotor speed commands, the CAN path's
// quantisation included.
Command from_can(const flight::sim::SimulatedEscs& escs, const flight::sim::RawCommandTransfer& raw, int actuators) {
  Command c;
  c.count = actuators;
  for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) {
    c.rotor[i] = escs.to_speed(raw.raw[i]);
    c.armed = c.armed || raw.raw[i] > 0;
  }
  return c;
}

// One simulated vehicle of the world: its plant, its topics, its step's samples and command.
struct SimVehicle {
  std::string ns;  // vehicle namespace ("" : none)
  std::unique_ptr<flight::sim::SimPlant> plant;
  std::unique_ptr<flight::dds::Writer<fm::ImuSample>> imu_w;
  std::unique_ptr<flight::dds::Writer<fm::PlantTruth>> truth_w;
  std::unique_ptr<flight::dds::Writer<fm::MotorFeedback>> motor_w;
  std::unique_ptr<flight::dds::Reader<fm::ActuatorCommand>> cmd_r;
  std::mutex owner_m;
  flight::dds::CommandOwner owner;  // the one flightd whose commands the motors obey
  flight::dds::StepMailbox<Command> mailbox;
  std::mutex latest_m;
  Command latest;
  int64_t latest_ns = 0;
  Command before_latest;  // real time: the command in effect until `latest` arrived
  Command cmd;
  // Real time: this step's integration starts with cmd_before and switches to cmd at cmd_from_ns,
  // when it arrived. Taking the newest command for the whole step, from its start, applied it up
  // to a step before it existed: the rotors answered faster than their lag, and flight-fit found
  // a motor lag 3.5 % short in every real-time flight of the nominal plant.
  Command cmd_before;
  int64_t cmd_from_ns = 0;
  bool reported_crash = false;
  std::mt19937_64 rng;
  fm::ImuSample imu;
  fm::PlantTruth truth;
  fm::MotorFeedback fb;
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-sim: simulated multirotor plant"};
  std::string model_path, plant_kind = "multirotor", disturbance_path;
  bool lockstep = false;
  double physics_hz = 1000.0, step_hz = 500.0, duration_s = 0.0, gyro_noise = 0.002, accel_noise = 0.02;
  double command_timeout_s = 0.2, step_timeout_s = 10.0;
  uint64_t seed = 1;
  int domain = 0, wait_truth_readers = 1, vehicles = 1;
  double spacing_m = 2.0;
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
  app.add_option("--vehicles", vehicles, "simulate this many vehicles, in namespaces v0, v1, ... (1: no namespace)")
      ->check(CLI::Range(1, 64));
  app.add_option("--spacing", spacing_m, "with --vehicles: vehicle i starts i * this far along y from --start, m")
      ->capture_default_str();
  std::string esc_can;
  std::vector<int> esc_nodes;
  double esc_status_hz = 100.0;
  app.add_option("--esc-can", esc_can,
                 "drive the rotors through simulated DroneCAN ESCs on this CAN interface (vcan0, or udp:PORT); with "
                 "--lockstep a step waits for its RawCommand too (flight-motors --lockstep)");
  app.add_option("--esc-node-ids", esc_nodes, "node IDs of the simulated ESCs, one per rotor (default 20, 21, ...)");
  app.add_option("--esc-status-rate", esc_status_hz,
                 "ESC Status rate of each simulated ESC, Hz (lockstep: of simulated time, at most one per step)")
      ->capture_default_str();
  int rt_priority = 0;
  app.add_option("--rt-priority", rt_priority,
                 "real time: SCHED_FIFO priority of the step loop and of the DDS threads delivering commands, with "
                 "memory locked, so that the simulated hardware keeps time under load (0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-sim [%l] %v");
  auto report_rt = [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); };

  std::unique_ptr<flight::sim::SimPlant> plant;
  std::function<std::unique_ptr<flight::sim::SimPlant>(const Eigen::Vector3d&)> make_plant;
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
    if (vehicles > 1) {
      spdlog::error("--vehicles applies to --plant multirotor only");
      return 2;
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
    make_plant = [vehicle](const Eigen::Vector3d& at) { return flight::sim::make_multirotor(vehicle, at); };
  }
  const int actuators = plant->actuator_count();
  const int substeps = static_cast<int>(std::lround(physics_hz / step_hz));
  if (!(step_hz > 0) || substeps < 1 || std::abs(substeps * step_hz - physics_hz) > 1e-6 * physics_hz) {
    spdlog::error("--physics-rate ({}) must be a whole multiple of --step-rate ({})", physics_hz, step_hz);
    return 2;
  }
  if (!esc_can.empty() && vehicles > 1) {
    spdlog::error("--esc-can drives one vehicle's rotors: it does not go with --vehicles");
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
  flight::dds::stop_on_signals(g_stop);
  // Fault injection: the first start (the one that finds no MARKER file, and leaves it) hangs
  // where its participant would be made, without a word and deaf to SIGTERM, as a process stuck
  // inside Fast DDS's creation is. Only SIGKILL ends it.
  if (const char* marker = std::getenv("FLIGHT_SIM_HANG_FIRST_START"); marker && !std::filesystem::exists(marker)) {
    std::ofstream(marker) << "hung\n";
    while (true) pause();
  }
  // Before the participant: the threads Fast DDS starts inherit the policy.
  if (rt_priority > 0 && !lockstep) flight::dds::run_process_in_real_time({rt_priority, report_rt});
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-sim", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  if (rt_priority > 0 && !lockstep) participant->deliver_in_real_time({rt_priority, report_rt});
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  const QosKind command = lockstep ? QosKind::lockstep : QosKind::command;
  // One plant and its topics per vehicle; a single vehicle keeps the process's own namespace
  // (FLIGHT_VEHICLE, usually none), a formation's vehicle i is "v<i>".
  std::vector<std::unique_ptr<SimVehicle>> world;
  for (int v = 0; v < vehicles; ++v) {
    auto sv = std::make_unique<SimVehicle>();
    SimVehicle& x = *sv;
    x.ns = vehicles == 1 ? participant->vehicle() : flight::dds::formation_vehicle(v);
    x.plant = v == 0 ? std::move(plant) : make_plant(start_v + Eigen::Vector3d(0.0, v * spacing_m, 0.0));
    x.rng.seed(seed + static_cast<uint64_t>(v));
    x.imu_w = participant->writer_in<fm::ImuSample, fm::ImuSamplePubSubType>(x.ns, topic::imu_sample, stream, err);
    x.truth_w = participant->writer_in<fm::PlantTruth, fm::PlantTruthPubSubType>(x.ns, topic::plant_truth, stream, err);
    // Through CAN, MotorFeedback is what flight-motors hears from the ESCs.
    if (esc_can.empty())
      x.motor_w = participant->writer_in<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(x.ns, topic::motor_feedback,
                                                                                          QosKind::sensor, err);
    x.cmd_r = participant->reader_in<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(
        x.ns, topic::actuator_command, command,
        [&x, actuators, lockstep](const fm::ActuatorCommand& m) {
          {
            std::lock_guard<std::mutex> l(x.owner_m);
            if (!x.owner.accept(m.controller_id(), static_cast<int64_t>(m.stamp_ns()), flight::rt::monotonic_ns())) {
              if (x.owner.rejected() == 1 || (x.owner.rejected() & 4095) == 0)
                spdlog::warn("commands of a second controller ({:#x}) ignored{}: {:#x} owns the motors ({} ignored so far)",
                             m.controller_id(), x.ns.empty() ? "" : " for " + x.ns, x.owner.owner(), x.owner.rejected());
              return;
            }
          }
          const Command c = from_msg(m, actuators);
          if (lockstep) {
            x.mailbox.put(m.step(), c);
          } else {
            std::lock_guard<std::mutex> l(x.latest_m);
            x.before_latest = x.latest;
            x.latest = c;
            x.latest_ns = flight::rt::monotonic_ns();
          }
        },
        err);
    if (!x.imu_w || !x.truth_w || (esc_can.empty() && !x.motor_w) || !x.cmd_r) {
      spdlog::error("{}", err);
      return 4;
    }
    world.push_back(std::move(sv));
  }

  // The simulated ESCs: a receiver thread feeds them frames, the step loop asks them for the
  // rotor commands and gives them the rotor speeds to report.
  std::unique_ptr<flight::can::CanPort> esc_port;
  std::unique_ptr<flight::sim::SimulatedEscs> escs;
  std::unique_ptr<flight::sim::RawCommandSteps> can_steps;  // lockstep: which RawCommand answers which step
  std::atomic<int64_t> sim_clock{0};                        // lockstep: the step being answered, ns
  uint64_t drop_raw_command = UINT64_MAX;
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
    // Lockstep: the ESCs live in simulated time, which starts at 0 with step 0.
    escs = std::make_unique<flight::sim::SimulatedEscs>(ec, *esc_port, lockstep ? 0 : flight::rt::monotonic_ns());
    if (lockstep) {
      can_steps = std::make_unique<flight::sim::RawCommandSteps>();
      if (const char* env = std::getenv("FLIGHT_SIM_DROP_RAW_COMMAND")) {
        drop_raw_command = std::strtoull(env, nullptr, 10);
        spdlog::warn("fault injection: the RawCommand answering step {} will be thrown away", drop_raw_command);
      }
    }
    esc_rx = std::thread([&] {
      flight::can::CanFrame f;
      std::string rx_err;
      uint64_t raw_index = 0;
      while (!g_stop.load()) {
        const int r = esc_port->receive(f, 50, &rx_err);
        if (r < 0) {
          spdlog::error("ESC bus: {}", rx_err);
          g_stop = true;
          break;
        }
        if (r != 1) continue;
        flight::sim::RawCommandTransfer t;
        bool took = false;
        {
          std::lock_guard<std::mutex> l(esc_m);
          took = escs->on_frame(f, lockstep ? sim_clock.load() : f.stamp_ns, &t);
        }
        if (!took || !can_steps) continue;
        if (raw_index++ == drop_raw_command) {
          spdlog::warn("fault injection: RawCommand transfer {} (transfer ID {}) thrown away", raw_index, t.transfer_id);
          continue;
        }
        can_steps->put(t);
      }
    });
    spdlog::info("rotors through {} simulated DroneCAN ESC(s) on {}", ec.node_ids.size(), esc_can);
  }
  auto stop_escs = [&] {
    g_stop = true;
    if (can_steps) can_steps->close();
    if (esc_rx.joinable()) esc_rx.join();
  };

  std::normal_distribution<double> gyro_n(0.0, gyro_noise), accel_n(0.0, accel_noise);

  if (lockstep) {
    spdlog::info("lockstep: waiting for the estimator, flightd and {} truth reader(s) of {} vehicle(s)", wait_truth_readers,
                 vehicles);
    // Discovery of many processes on a loaded machine takes longer: 30 s, and 5 s more per vehicle.
    const bool ok = flight::dds::wait_until(
        [&] {
          for (const auto& x : world)
            if (x->imu_w->matched() < 1 || x->truth_w->matched() < wait_truth_readers || x->cmd_r->matched() < 1) return false;
          return true;
        },
        std::chrono::seconds(30 + 5 * (vehicles - 1)), &g_stop);
    if (!ok) {
      for (const auto& x : world)
        spdlog::error("lockstep: {} did not appear in time (imu readers {}, truth readers {}, command writers {})",
                      x->ns.empty() ? "the other processes" : "vehicle " + x->ns + "'s processes", x->imu_w->matched(),
                      x->truth_w->matched(), x->cmd_r->matched());
      return flight::dds::kExitStartStalled;
    }
    // Fault injection: the first start (the one that finds no MARKER file, and leaves it) is
    // reported as stalled, as one with a neighbour that never matched would be.
    if (const char* marker = std::getenv("FLIGHT_SIM_STALL_FIRST_START"); marker && !std::filesystem::exists(marker)) {
      std::ofstream(marker) << "stalled\n";
      spdlog::error("fault injection: this start is reported as stalled");
      return flight::dds::kExitStartStalled;
    }
  }
  spdlog::info("{} at {} Hz (physics {} Hz), {} vehicle(s), {}", lockstep ? "lockstep" : "real time", step_hz, physics_hz,
               vehicles, world[0]->plant->describe());

  if (rt_priority > 0 && !lockstep) {
    const auto r = flight::rt::configure_sched_fifo(rt_priority);
    report_rt(r.ok, "step loop: " + r.message);
  }
  const int64_t t0_wall = flight::rt::monotonic_ns();
  uint32_t seq = 0;
  uint64_t resent_steps = 0;
  uint64_t drop_command_of_step = UINT64_MAX;
  if (const char* env = std::getenv("FLIGHT_SIM_DROP_COMMAND_OF_STEP"); env && lockstep) {
    drop_command_of_step = std::strtoull(env, nullptr, 10);
    spdlog::warn("fault injection: the first command of step {} will be thrown away", drop_command_of_step);
  }
  // Real time: how late after its step's time each step's messages are written (the step loop's
  // wake-up and the physics before it): the start of the sensor path, told at exit.
  flight::rt::LatencyHistogram write_late;
  for (uint64_t k = 0; !g_stop.load(); ++k) {
    const int64_t t_ns = lockstep ? static_cast<int64_t>(k) * step_ns : t0_wall + static_cast<int64_t>(k) * step_ns;
    if (lockstep) sim_clock = t_ns;
    if (duration_s > 0 && static_cast<double>(k) * (1.0 / step_hz) > duration_s) break;
    for (auto& xp : world) {
      SimVehicle& x = *xp;
      x.imu = fm::ImuSample{};
      x.imu.stamp_ns(static_cast<uint64_t>(t_ns));
      x.imu.sample_stamp_ns(static_cast<uint64_t>(t_ns));
      x.imu.seq(seq);
      x.imu.step(k);
      x.truth = fm::PlantTruth{};
      x.truth.stamp_ns(static_cast<uint64_t>(t_ns));
      x.truth.seq(seq);
      x.truth.step(k);
      x.fb = fm::MotorFeedback{};
      x.fb.stamp_ns(static_cast<uint64_t>(t_ns));
      x.fb.seq(seq);
      const flight::sim::Sensed sensed = x.plant->fill(x.truth, x.fb);
      for (int i = 0; i < 3; ++i) {
        x.imu.gyro_radps()[i] = sensed.gyro_radps[i] + gyro_n(x.rng);
        x.imu.accel_mps2()[i] = sensed.specific_force[i] + accel_n(x.rng);
      }
      if (!lockstep) write_late.record(flight::rt::monotonic_ns() - t_ns);
      x.truth_w->write(x.truth);
      x.imu_w->write(x.imu);
      if (x.motor_w) x.motor_w->write(x.fb);
      if (x.plant->crashed() && !x.reported_crash) {
        x.reported_crash = true;
        spdlog::error("crash{} at t = {:.3f} s, {}", x.ns.empty() ? "" : " of " + x.ns, static_cast<double>(t_ns) * 1e-9,
                      x.plant->where());
      }
    }
    ++seq;

    if (lockstep) {
      // Fast DDS can lose a reliable transient-local sample while a match is still forming, so
      // a step whose command is late is sent again (every process answers a repeated step by
      // repeating its answer) before the neighbours are declared dead. With several vehicles
      // the step waits for each in turn: the world moves on only when all have answered.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(step_timeout_s * 1000));
      for (auto& xp : world) {
        SimVehicle& x = *xp;
        std::optional<Command> c;
        // Through CAN the step also waits for its RawCommand, which flight-motors sends once it has
        // the ActuatorCommand: a step sent again reaches it too, should it have missed the first.
        std::optional<flight::sim::RawCommandTransfer> raw;
        auto answered = [&] { return c && (!can_steps || raw); };
        while (!g_stop.load()) {
          const auto now = std::chrono::steady_clock::now();
          const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
          if (left.count() <= 0) break;
          const auto round_end = now + std::min(left, kResendAfter);
          if (!c) {
            c = x.mailbox.take(k, std::min(left, kResendAfter));
            if (c && k == drop_command_of_step) {
              drop_command_of_step = UINT64_MAX;
              c.reset();
              x.mailbox.forget(k);
              std::this_thread::sleep_for(kResendAfter);  // late, as a lost command would be
            }
          }
          if (c && can_steps && !raw) {
            const auto wait = std::max(std::chrono::milliseconds(0), std::chrono::duration_cast<std::chrono::milliseconds>(
                                                                         round_end - std::chrono::steady_clock::now()));
            flight::sim::RawCommandTransfer t;
            std::string why;
            const auto r = can_steps->take(k, wait, t, why);
            if (r == flight::sim::RawCommandSteps::Result::broken) {
              spdlog::error("lockstep through CAN at step {} (t = {:.3f} s): {}; stopping the flight", k,
                            static_cast<double>(t_ns) * 1e-9, why);
              return kExitCanPairingBroken;
            }
            if (r == flight::sim::RawCommandSteps::Result::ok) raw = t;
          }
          if (answered()) break;
          if (std::chrono::steady_clock::now() >= deadline) break;
          ++resent_steps;
          spdlog::warn("lockstep: no {}{} for step {} after {} ms; sending the step again",
                       c ? "RawCommand on " + esc_can : std::string("command"), x.ns.empty() ? "" : " of " + x.ns, k,
                       kResendAfter.count());
          x.truth_w->write(x.truth);
          x.imu_w->write(x.imu);
        }
        if (!answered()) {
          if (g_stop.load()) break;
          if (!c)
            spdlog::error("lockstep: no ActuatorCommand{} for step {} within {} s: flightd or the estimator is not answering",
                          x.ns.empty() ? "" : " of " + x.ns, k, step_timeout_s);
          else
            spdlog::error(
                "lockstep: the ActuatorCommand for step {} came, but no RawCommand answering it (transfer {}, transfer ID "
                "{}) reached the simulated ESCs on {} within {} s ({} RawCommand transfers received, {} frames dropped): "
                "flight-motors is not answering, or the frame was lost on the bus",
                k, k + 1, k & 31, esc_can, step_timeout_s, can_steps->received(), escs->reassembly().dropped());
          return k == 0 ? flight::dds::kExitStartStalled : 6;
        }
        x.cmd = *c;
        if (raw) {
          // The rotors follow what came over CAN; the DDS command only confirms the pairing.
          const auto expected = flight::sim::raw_for(escs->calibration(), c->armed, c->rotor.data(), c->count, actuators);
          if (auto e = flight::sim::compare_answer(*raw, expected, actuators, k); !e.empty()) {
            spdlog::error("lockstep through CAN: {}; stopping the flight", e);
            return kExitCanPairingBroken;
          }
          x.cmd = from_can(*escs, *raw, actuators);
          std::array<double, flight::sim::kMaxEscs> measured{};
          for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) measured[i] = x.fb.rotor_speed_radps()[i];
          std::lock_guard<std::mutex> l(esc_m);
          escs->tick(t_ns, measured);
        }
      }
      if (g_stop.load()) break;
    } else if (escs) {
      SimVehicle& x = *world[0];
      flight::rt::sleep_until_ns(t_ns + step_ns);
      const int64_t now = flight::rt::monotonic_ns();
      std::array<double, flight::sim::kMaxEscs> measured{};
      for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) measured[i] = x.fb.rotor_speed_radps()[i];
      std::lock_guard<std::mutex> l(esc_m);
      escs->tick(now, measured);
      const auto w = escs->commanded(now);
      x.cmd = Command{};
      x.cmd.armed = escs->armed(now);
      for (int i = 0; i < actuators && i < flight::sim::kMaxEscs; ++i) x.cmd.rotor[i] = w[i];
    } else {
      flight::rt::sleep_until_ns(t_ns + step_ns);
      for (auto& xp : world) {
        SimVehicle& x = *xp;
        std::lock_guard<std::mutex> l(x.latest_m);
        x.cmd = x.latest;
        x.cmd_before = x.before_latest;
        x.cmd_from_ns = x.latest_ns;
        if (flight::rt::monotonic_ns() - x.latest_ns > static_cast<int64_t>(command_timeout_s * 1e9)) x.cmd = x.cmd_before = Command{};
      }
    }
    const bool causal = !lockstep && !escs;
    for (auto& xp : world)
      for (int i = 0; i < substeps; ++i) {
        SimVehicle& x = *xp;
        // Real time: a command acts from when it arrived, splitting the substep it arrived in.
        const double into = causal ? static_cast<double>(x.cmd_from_ns - t_ns) * 1e-9 - i * h : 0.0;
        if (into >= h) {
          x.plant->step(h, x.cmd_before.rotor);
        } else if (into > 0.0) {
          x.plant->step(into, x.cmd_before.rotor);
          x.plant->step(h - into, x.cmd.rotor);
        } else {
          x.plant->step(h, x.cmd.rotor);
        }
      }
  }
  for (auto& xp : world) {
    xp->mailbox.close();
    participant->close(xp->cmd_r);
  }
  stop_escs();
  if (escs) {
    const auto& st = escs->stats();
    const auto& rc = escs->reassembly();
    spdlog::info("simulated ESCs: {} RawCommand, {} Status and {} NodeStatus sent, {} send errors, {} frames dropped",
                 st.raw_commands, st.status_sent, st.node_status_sent, st.send_errors, rc.dropped());
    if (can_steps)
      spdlog::info("lockstep through CAN: {} RawCommand transfers received, each paired with its step",
                   can_steps->received());
  }
  if (!lockstep) spdlog::info("sensor path: a step's messages were written {} after the step's time", write_late.summary());
  spdlog::info("stopped after {} steps{}", seq, resent_steps ? fmt::format(", {} sent again", resent_steps) : std::string());
  return 0;
}
