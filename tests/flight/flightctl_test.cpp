// flightctl against a running real-time stack (flight-sim, flight-mocap, flight-estimator, flightd
// as separate processes on a DDS domain of their own): status, refusals, arm, setpoint, land.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {

using flight::test::spawn;
using flight::test::slurp;

using Result = flight::test::RunResult;

class FlightctlAgainstStack : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flightctl-test-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    setenv("FLIGHT_DOMAIN_ID", std::to_string(flight::test::leased_domain(40, 89)).c_str(), 1);
    const std::string bin = FLIGHT_BIN_DIR, src = FLIGHT_SOURCE_DIR;
    const std::string model = src + "/deploy/models/quadrotor.yaml";
    start({bin + "/flight-sim", "--model", model}, "sim");
    start({bin + "/flight-mocap"}, "mocap");
    start({bin + "/flight-estimator"}, "estimator");
    start({bin + "/flightd", "--config", src + "/deploy/config/flightd.yaml", "--plugin-dir", FLIGHT_PLUGIN_DIR}, "flightd");
  }
  void TearDown() override { flight::test::stop_all(pids_); }
  void start(const std::vector<std::string>& argv, const std::string& name) {
    const pid_t p = spawn(argv, (dir_ / (name + ".log")).string());
    ASSERT_GT(p, 0) << "cannot start " << argv[0];
    pids_.push_back(p);
  }
  Result ctl(std::vector<std::string> args) {
    args.insert(args.begin(), FLIGHT_BIN_DIR "/flightctl");
    return flight::test::run(args, (dir_ / "ctl.txt").string());
  }
  nlohmann::json status() {
    const auto r = ctl({"--json", "status"});
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(r.out, nullptr, false);
  }
  std::string log(const std::string& name) {
    std::ifstream f(dir_ / (name + ".log"));
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  fs::path dir_;
  std::vector<pid_t> pids_;
};

}  // namespace

TEST_F(FlightctlAgainstStack, ArmSetpointLandDisarm) {
  auto s = status();
  ASSERT_TRUE(s.is_object()) << log("flightd");
  EXPECT_EQ(s["mode"], "disarmed");
  EXPECT_EQ(s["controller"], "pid_cascade");

  auto r = ctl({"setpoint", "0", "0", "1"});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("disarmed"), std::string::npos) << r.out;

  // The estimate needs the first mocap sample; give the stack a moment, then arm.
  for (int i = 0; i < 20 && (r = ctl({"arm"})).code != 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_EQ(r.code, 0) << r.out << log("flightd");
  EXPECT_NE(r.out.find("armed"), std::string::npos);

  r = ctl({"setpoint", "0", "0", "nan"});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("non-finite"), std::string::npos) << r.out;
  r = ctl({"setpoint", "0", "0", "900"});
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("outside"), std::string::npos) << r.out;

  r = ctl({"setpoint", "0", "0", "1"});
  ASSERT_EQ(r.code, 0) << r.out;
  std::this_thread::sleep_for(std::chrono::seconds(4));
  s = status();
  EXPECT_EQ(s["mode"], "position");
  EXPECT_TRUE(s["armed"].get<bool>());
  EXPECT_GT(s["cycles"].get<uint64_t>(), 1500u);  // > 3 s at 500 Hz
  EXPECT_GT(s["wake_latency"]["count"].get<uint64_t>(), 1500u);
  EXPECT_EQ(s["plugin_errors"].get<uint64_t>(), 0u);

  r = ctl({"land"});
  ASSERT_EQ(r.code, 0) << r.out;
  // 1 m at 0.4 m/s, then 0.5 s on the ground: disarmed within ~4 s.
  bool disarmed = false;
  for (int i = 0; i < 40 && !disarmed; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    disarmed = status()["mode"] == "disarmed";
  }
  EXPECT_TRUE(disarmed) << status().dump(2);
  EXPECT_NE(status()["last_event"].get<std::string>().find("landed"), std::string::npos);
}

// Follow mode in real time: flightctl follow tracks flight-ground's stream (at rest 1.5 m up);
// when the station stops, flightd hovers where it is (setpoint_lost_hover). What comes after (the
// landing) is asserted in lockstep (failsafe_flight_test): kept short here, since a real-time
// flight on a loaded machine can meet the estimate's own freshness limit.
TEST_F(FlightctlAgainstStack, FollowThenTheGroundStationStops) {
  const pid_t ground = spawn({FLIGHT_BIN_DIR "/flight-ground", "--pattern", "hold", "--start", "0", "0", "1.5"},
                             (dir_ / "ground.log").string());
  ASSERT_GT(ground, 0);
  pids_.push_back(ground);
  // Discovery, and the estimator's first poses.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  Result r;
  for (int i = 0; i < 20 && (r = ctl({"arm"})).code != 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  ASSERT_EQ(r.code, 0) << r.out << log("flightd");
  r = ctl({"follow"});
  EXPECT_EQ(r.code, 1) << "armed on the ground: nothing to follow from yet\n" << r.out;
  r = ctl({"setpoint", "0", "0", "1"});
  ASSERT_EQ(r.code, 0) << r.out;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  r = ctl({"follow"});
  ASSERT_EQ(r.code, 0) << r.out << log("flightd");
  EXPECT_NE(r.out.find("following"), std::string::npos) << r.out;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  auto s = status();
  EXPECT_EQ(s["mode"], "follow") << s.dump(2);
  kill(ground, SIGTERM);
  bool hovering = false;
  for (int i = 0; i < 20 && !hovering; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    hovering = status()["mode"] == "setpoint_lost_hover";
  }
  EXPECT_TRUE(hovering) << status().dump(2) << log("flightd");
  EXPECT_NE(log("flightd").find("setpoint link lost ("), std::string::npos) << log("flightd");
}

TEST(Flightctl, NoDaemonIsAClearError) {
  setenv("FLIGHT_DOMAIN_ID", std::to_string(flight::test::leased_domain(210, 229)).c_str(), 1);  // a domain with no flightd in it
  const std::string out = (fs::temp_directory_path() / ("flightctl-none-" + std::to_string(getpid()))).string();
  const pid_t p = spawn({FLIGHT_BIN_DIR "/flightctl", "--timeout", "1", "status"}, out);
  int st = 0;
  waitpid(p, &st, 0);
  std::ifstream f(out);
  const std::string text(std::istreambuf_iterator<char>(f), {});
  EXPECT_EQ(WEXITSTATUS(st), 2);
  EXPECT_NE(text.find("no flightd answers"), std::string::npos) << text;
}
