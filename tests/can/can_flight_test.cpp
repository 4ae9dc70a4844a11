// A whole flight through the CAN code path on this machine, whose kernel has no CAN: flightd ->
// flight-motors -> DroneCAN RawCommand on the loopback UDP bus -> flight-sim's simulated ESCs ->
// ESC Status -> flight-motors -> MotorFeedback, in real time and in lockstep (where each step
// waits for its RawCommand, so the figures are exact and repeatable). The same flights on a real
// SocketCAN bus run in the socketcan-vm guest (vm/). Also a RawCommand lost in lockstep, and the
// processes' answers to a wrong configuration.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"

namespace fs = std::filesystem;
using flight::test::run;

namespace {
const std::string kBin = FLIGHT_BINARY_DIR "/bin/";
const std::string kModel = FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml";

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return f ? nlohmann::json::parse(f, nullptr, false) : nlohmann::json();
}

struct CanRun {
  int code = -1;
  std::string out, sim_log;
  nlohmann::json summary, motors_stats;
};

// One lockstep flight of can_hover through the loopback bus at 250 Hz; `tag` keeps runs apart.
CanRun fly_lockstep(const std::string& tag, int port_offset) {
  const fs::path dir = fs::temp_directory_path() / ("flight-can-lockstep-" + tag + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string bus = "udp:" + std::to_string(20000 + (getpid() + port_offset) % 20000);
  CanRun c;
  const auto r = run({kBin + "flight-sitl", "--can", bus, "--lockstep", "--rate", "250", "--quiet", "--mission",
                      FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml", "--run-dir", dir.string(), "--json",
                      (dir / "summary.json").string(), "--timeout", "200"},
                     (dir / "out.txt").string());
  c.code = r.code;
  c.out = r.out;
  c.summary = read_json(dir / "summary.json");
  c.motors_stats = read_json(dir / "motors-stats.json");
  c.sim_log = flight::test::slurp((dir / "flight-sim.log").string());
  fs::remove_all(dir);
  return c;
}
}  // namespace

TEST(CanFlight, HoverAndStepThroughTheBus) {
  const fs::path dir = fs::temp_directory_path() / ("flight-can-flight-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bus = "udp:" + std::to_string(20000 + getpid() % 20000);
  const auto r = run({kBin + "flight-sitl", "--can", bus, "--rate", "250", "--quiet", "--mission",
                      FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml", "--run-dir", dir.string(), "--json",
                      (dir / "summary.json").string(), "--timeout", "120"},
                     (dir / "out.txt").string());
  const auto s = read_json(dir / "summary.json");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(s.is_object());
  EXPECT_TRUE(s["ok"].get<bool>());
  EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.01);
  EXPECT_LT(s["step"]["max_m"].get<double>(), 0.6);
  const auto& m = s["motors"];
  EXPECT_EQ(m["online_mask_throughout"].get<int>(), 0xF);
  EXPECT_EQ(m["fault_flags_seen"].get<int>(), 0);
  // Status at 100 Hz from four ESCs: flight-motors publishes after each new one.
  EXPECT_GT(m["feedback_samples"].get<int>(), 1000);
  // Hovering takes about half of full speed.
  EXPECT_GT(m["mean_rotor_speed_radps"].get<double>(), 300.0);
  const auto st = read_json(dir / "motors-stats.json");
  ASSERT_TRUE(st.is_object()) << "flight-motors wrote no stats";
  EXPECT_EQ(st["send_errors"].get<int>(), 0);
  EXPECT_EQ(st["non_finite"].get<int>(), 0);
  EXPECT_GT(st["raw_commands_sent"].get<int>(), 3000);  // 250 Hz for ~25 s armed
  // Every armed command became one RawCommand; the zeros are the disarmed commands, the one at
  // exit, and those sent at 50 Hz before flightd's first command (the start counts as a timeout).
  EXPECT_LE(st["commands"].get<int>() - st["raw_commands_sent"].get<int>(), st["zero_commands_sent"].get<int>());
  EXPECT_EQ(st["timeouts"].get<int>(), 0);
  EXPECT_LT(st["frames_dropped"].get<double>(), 0.001 * st["frames_received"].get<double>() + 3);
  fs::remove_all(dir);
}

TEST(CanFlight, LockstepThroughTheBusIsStrictAndDeterministic) {
  // Each step waits for its ActuatorCommand on DDS and for its RawCommand on the bus: however
  // loaded the machine, the flight is the same one, so every check is strict.
  const CanRun a = fly_lockstep("a", 0), b = fly_lockstep("b", 7);
  for (const CanRun* r : {&a, &b}) {
    ASSERT_EQ(r->code, 0) << r->out;
    const auto& s = r->summary;
    ASSERT_TRUE(s.is_object());
    EXPECT_TRUE(s["ok"].get<bool>());
    EXPECT_TRUE(s["lockstep"].get<bool>());
    EXPECT_LT(s["hover"]["rms_m"].get<double>(), 0.01);
    EXPECT_LT(s["step"]["max_m"].get<double>(), 0.6);
    EXPECT_EQ(s["motors"]["online_mask_throughout"].get<int>(), 0xF) << s["motors"].dump();
    EXPECT_EQ(s["motors"]["fault_flags_seen"].get<int>(), 0) << s["motors"].dump();
    EXPECT_GT(s["motors"]["mean_rotor_speed_radps"].get<double>(), 300.0);
    const auto& st = r->motors_stats;
    ASSERT_TRUE(st.is_object()) << "flight-motors wrote no stats";
    // One RawCommand per step, armed or not, and not one more: no zero stream, no last zero.
    EXPECT_GT(st["steps"].get<int>(), 4500);  // landed after 20 s at 250 Hz
    EXPECT_EQ(st["steps"].get<int>(), st["raw_commands_sent"].get<int>() + st["zero_commands_sent"].get<int>());
    EXPECT_EQ(st["steps"].get<int>(), st["commands"].get<int>());
    EXPECT_EQ(st["skipped_steps"].get<int>(), 0);
    EXPECT_EQ(st["timeouts"].get<int>(), 0);
    EXPECT_EQ(st["send_errors"].get<int>(), 0);
    EXPECT_EQ(st["frames_dropped"].get<int>(), 0);
    // The simulator paired every RawCommand transfer it received with its step.
    EXPECT_NE(r->sim_log.find("each paired with its step"), std::string::npos) << r->sim_log;
    // (The step flight-sitl's stop interrupts may have been answered or not.)
    const auto at = r->sim_log.find("lockstep through CAN: ");
    ASSERT_NE(at, std::string::npos) << r->sim_log;
    const long paired = std::strtol(r->sim_log.c_str() + at + 22, nullptr, 10);
    EXPECT_GE(paired, st["steps"].get<long>() - 1);
    EXPECT_LE(paired, st["steps"].get<long>());
  }
  // Deterministic: the same figures to the last bit, as the lockstep flights without CAN.
  for (const char* phase : {"takeoff", "hover", "step", "land"}) {
    EXPECT_EQ(a.summary[phase]["rms_m"], b.summary[phase]["rms_m"]) << phase;
    EXPECT_EQ(a.summary[phase]["max_m"], b.summary[phase]["max_m"]) << phase;
    EXPECT_EQ(a.summary[phase]["samples"], b.summary[phase]["samples"]) << phase;
  }
  EXPECT_EQ(a.summary["step"]["overshoot_pct"], b.summary["step"]["overshoot_pct"]);
  EXPECT_EQ(a.summary["final_position_m"], b.summary["final_position_m"]);
  std::printf("lockstep through CAN: hover rms %.4f mm, step max %.2f cm, %d steps, %.1f s wall (and %.1f s)\n",
              a.summary["hover"]["rms_m"].get<double>() * 1e3, a.summary["step"]["max_m"].get<double>() * 1e2,
              a.motors_stats["steps"].get<int>(), a.summary["wall_s"].get<double>(), b.summary["wall_s"].get<double>());
}

TEST(CanFlight, ALostRawCommandStopsTheLockstepFlightAndSaysWhy) {
  // The RawCommand answering step 200 never reaches the simulated ESCs: the step cannot advance,
  // so the motors never run on another step's command; after --step-timeout the simulator stops
  // the flight and names what was missing, and flight-sitl fails.
  setenv("FLIGHT_SIM_DROP_RAW_COMMAND", "200", 1);
  const CanRun r = fly_lockstep("lost", 13);
  unsetenv("FLIGHT_SIM_DROP_RAW_COMMAND");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("flight-sim exited with code 6"), std::string::npos) << r.out;
  EXPECT_NE(r.sim_log.find("the ActuatorCommand for step 200 came, but no RawCommand answering it"), std::string::npos)
      << r.sim_log;
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_FALSE(r.summary["ok"].get<bool>());
}

TEST(CanFlight, WrongConfigurationIsAClearError) {
  const fs::path out = fs::temp_directory_path() / ("flight-can-cfg-" + std::to_string(getpid()) + ".txt");
  auto r = run({kBin + "flight-motors", "--interface", "nosuchcan0", "--model", kModel}, out.string());
  EXPECT_EQ(r.code, 5);
  EXPECT_NE(r.out.find("SocketCAN"), std::string::npos) << r.out;  // this kernel: no CAN at all
  r = run({kBin + "flight-motors", "--interface", "udp:40000", "--model", kModel, "--node-id", "300"}, out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--node-id"), std::string::npos) << r.out;
  const fs::path cal = fs::temp_directory_path() / ("flight-can-cal-" + std::to_string(getpid()) + ".yaml");
  std::ofstream(cal) << "calibration: [[0, 0], [500, 9000]]\n";
  r = run({kBin + "flight-motors", "--interface", "udp:40000", "--model", kModel, "--calibration", cal.string()}, out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("0..8191"), std::string::npos) << r.out;
  r = run({kBin + "flight-sim", "--model", kModel, "--esc-can", "udp:40000", "--vehicles", "2"}, out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--vehicles"), std::string::npos) << r.out;
  r = run({kBin + "flight-sim", "--model", kModel, "--esc-can", "udp:40000", "--esc-node-ids", "20", "21"}, out.string());
  EXPECT_EQ(r.code, 2);
  fs::remove(out);
  fs::remove(cal);
}
