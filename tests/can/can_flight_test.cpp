// A whole flight through the CAN code path on this machine, whose kernel has no CAN: flightd ->
// flight-motors -> DroneCAN RawCommand on the loopback UDP bus -> flight-sim's simulated ESCs ->
// ESC Status -> flight-motors -> MotorFeedback. The same flight on a real SocketCAN bus runs in
// the socketcan-vm guest (vm/). Also the processes' answers to a wrong configuration.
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
  r = run({kBin + "flight-sim", "--model", kModel, "--lockstep", "--esc-can", "udp:40000"}, out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("real time only"), std::string::npos) << r.out;
  r = run({kBin + "flight-sim", "--model", kModel, "--esc-can", "udp:40000", "--esc-node-ids", "20", "21"}, out.string());
  EXPECT_EQ(r.code, 2);
  fs::remove(out);
  fs::remove(cal);
}
