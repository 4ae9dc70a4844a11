// Hot-swap against a running real-time stack, with hostile and broken plugins: each is refused
// before the switch or rolled back after it, with a reason that names what went wrong, and the
// vehicle keeps flying on pid_cascade. Then 200 swaps back and forth: no leak, no fd growth.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {

using flight::test::spawn;

using Result = flight::test::RunResult;

// flightd reads a config written here: plugins from a directory of this test's own, and swap
// timings short enough for a test.
class SwapAgainstStack : public ::testing::Test {
 protected:
  void start_stack(const std::string& swap_yaml) {
    dir_ = fs::temp_directory_path() / ("flight-swap-faults-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    plugins_ = dir_ / "plugins";
    fs::create_directories(plugins_);
    for (const char* p : {"pid_cascade.so", "lqr.so"}) fs::copy_file(fs::path(FLIGHT_PLUGIN_DIR) / p, plugins_ / p);
    for (const char* p : {"segv_create.so", "segv_step.so", "hang.so", "alloc_bomb.so", "nan_later.so", "drift.so", "bad_abi.so"})
      fs::copy_file(fs::path(FLIGHT_FAULT_PLUGIN_DIR) / p, plugins_ / p);
    fs::copy_file(fs::path(FLIGHT_PLUGIN_DIR) / "lqr.so", plugins_ / "writable.so");
    chmod((plugins_ / "writable.so").c_str(), 0666);
    fs::create_symlink(fs::path(FLIGHT_PLUGIN_DIR) / "lqr.so", plugins_ / "escape.so");
    const std::string src = FLIGHT_SOURCE_DIR;
    std::ofstream(dir_ / "flightd.yaml") << "vehicle_model: " << src << "/deploy/models/quadrotor.yaml\n"
                                         << "loop_rate_hz: 500\nplugin:\n  name: pid_cascade\n  dir: " << plugins_.string()
                                         << "\n"
                                         // A shared 2-core machine running the suite can hold the
                                         // SCHED_OTHER estimator back for 100 ms; this test is about
                                         // swaps, not about those failsafes (tests/faults and
                                         // tests/link have them).
                                         << "failsafe:\n  estimate_timeout_s: 0.5\n  mocap_timeout_s: 0.5\n"
                                         << swap_yaml;
    setenv("FLIGHT_DOMAIN_ID", std::to_string(flight::test::leased_domain(90, 109)).c_str(), 1);
    const std::string bin = FLIGHT_BIN_DIR;
    start({bin + "/flight-sim", "--model", src + "/deploy/models/quadrotor.yaml"}, "sim");
    start({bin + "/flight-mocap"}, "mocap");
    start({bin + "/flight-estimator"}, "estimator");
    start({bin + "/flightd", "--config", (dir_ / "flightd.yaml").string()}, "flightd");
    flightd_pid_ = pids_.back();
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
  nlohmann::json json_of(const std::vector<std::string>& args) {
    const auto r = ctl(args);
    return nlohmann::json::parse(r.out, nullptr, false);
  }
  std::string log(const std::string& name) {
    std::ifstream f(dir_ / (name + ".log"));
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  void fly_to_one_metre() {
    Result r{1, ""};
    for (int i = 0; i < 20 && (r = ctl({"arm"})).code != 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(250));
    ASSERT_EQ(r.code, 0) << r.out << log("flightd");
    r = ctl({"setpoint", "0", "0", "1"});
    ASSERT_EQ(r.code, 0) << r.out << log("flightd");
    std::this_thread::sleep_for(std::chrono::seconds(3));
  }
  void expect_flying_on(const std::string& controller) {
    const auto s = json_of({"--json", "status"});
    ASSERT_TRUE(s.is_object());
    EXPECT_EQ(s["controller"], controller) << s.dump(2);
    EXPECT_EQ(s["mode"], "position") << s.dump(2);
  }
  long proc_value(const std::string& key) {
    std::ifstream f("/proc/" + std::to_string(flightd_pid_) + "/status");
    for (std::string line; std::getline(f, line);)
      if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
    return -1;
  }
  // Mappings of plugin libraries in flightd's address space.
  long plugin_mappings() {
    std::ifstream f("/proc/" + std::to_string(flightd_pid_) + "/maps");
    long n = 0;
    for (std::string line; std::getline(f, line);) n += line.find(plugins_.string()) != std::string::npos;
    return n;
  }
  long open_fds() {
    long n = 0;
    for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(flightd_pid_) + "/fd")) {
      (void)e;
      ++n;
    }
    return n;
  }
  fs::path dir_, plugins_;
  std::vector<pid_t> pids_;
  pid_t flightd_pid_ = -1;
};

}  // namespace

TEST_F(SwapAgainstStack, HostilePluginsAreRefusedOrRolledBackAndTheVehicleKeepsFlying) {
  start_stack("swap:\n  shadow_s: 0.3\n  window_s: 3.0\n  vet_timeout_s: 1.0\n");
  ASSERT_NO_FATAL_FAILURE(fly_to_one_metre());
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"segv_create", "crashed in create"},
      {"segv_step", "crashed in step() call 101"},
      {"hang", "stuck in step()"},
      {"alloc_bomb", "crashed in step()"},
      {"bad_abi", "ABI"},
      {"writable", "world-writable"},
      {"escape", "outside the plugin directory"},
      {std::string(FLIGHT_PLUGIN_DIR) + "/lqr.so", "outside the plugin directory"},
      {"no_such_controller", "does not exist"}};
  for (const auto& [plugin, why] : refused) {
    const auto r = ctl({"swap", plugin});
    EXPECT_EQ(r.code, 1) << plugin << ": " << r.out;
    EXPECT_NE(r.out.find(why), std::string::npos) << plugin << ": " << r.out;
    ASSERT_NO_FATAL_FAILURE(expect_flying_on("pid_cascade"));
  }
  // These pass vetting and the shadow run, fly, then go wrong: the window catches them.
  const std::vector<std::pair<std::string, std::string>> rolled = {{"nan_later", "non-finite"},
                                                                   {"drift", "tracking error grew"}};
  for (const auto& [plugin, why] : rolled) {
    const auto r = ctl({"swap", plugin});
    EXPECT_EQ(r.code, 0) << plugin << ": " << r.out;
    nlohmann::json last;
    for (int i = 0; i < 40; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      const auto p = json_of({"--json", "plugins"});
      if (p.is_object() && !p["swaps"].empty() && p["swaps"].back().value("final", false)) {
        last = p["swaps"].back();
        break;
      }
    }
    ASSERT_TRUE(last.is_object()) << plugin << log("flightd");
    EXPECT_EQ(last["to"], plugin);
    EXPECT_NE(last["result"].get<std::string>().find("rolled_back: " + why), std::string::npos) << last.dump();
    // missed_cycles is reported but not judged here: in real time on a shared machine the loop
    // misses deadlines with or without a swap; bench/rt compares the two.
    EXPECT_TRUE(last.contains("missed_cycles")) << last.dump();
    ASSERT_NO_FATAL_FAILURE(expect_flying_on("pid_cascade"));
  }
  const auto p = json_of({"--json", "plugins"});
  EXPECT_EQ(p["active"], "pid_cascade") << p.dump(2);
  EXPECT_NE(std::find(p["installed"].begin(), p["installed"].end(), "lqr"), p["installed"].end()) << p.dump(2);
  // The rolled-back instances were handed back and destroyed: only the active one is loaded.
  EXPECT_EQ(p["loaded"].size(), 1u) << p.dump(2);
}

// Issue 19: a swap's params are checked against the candidate's params.yaml; the reply names
// the key, and the vehicle keeps flying on the controller it had.
TEST_F(SwapAgainstStack, SwapWithParamsTheSchemaRefusesIsRefusedWithTheKeyNamed) {
  start_stack("swap:\n  shadow_s: 0.3\n  window_s: 3.0\n  vet_timeout_s: 2.0\n");
  ASSERT_NO_FATAL_FAILURE(fly_to_one_metre());
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"weight: {rate: 1e6}", "weight.rate = 1e+06 is outside [0, 1000]"},
      {"wieght: {rate: 0.1}", "unknown key wieght (did you mean weight?)"},
      {"not params at all", "params must be a mapping"}};
  for (const auto& [params, why] : refused) {
    const fs::path file = dir_ / "swap_params.yaml";
    std::ofstream(file) << params << "\n";
    const auto r = ctl({"swap", "lqr", "--params", file.string()});
    EXPECT_EQ(r.code, 1) << params << ": " << r.out;
    EXPECT_NE(r.out.find(why), std::string::npos) << params << ": " << r.out;
    ASSERT_NO_FATAL_FAILURE(expect_flying_on("pid_cascade"));
  }
}

TEST_F(SwapAgainstStack, TwoHundredSwapsLeakNothing) {
  start_stack("swap:\n  shadow_s: 0.02\n  blend_s: 0.02\n  window_s: 0.04\n");
  ASSERT_NO_FATAL_FAILURE(fly_to_one_metre());
  long rss_warm = 0, fds_warm = 0, maps_warm = 0;
  int switched = 0;
  for (int i = 0; i < 200; ++i) {
    const auto r = ctl({"swap", i % 2 == 0 ? "lqr" : "pid_cascade"});
    switched += r.code == 0;
    // Measured after 100 swaps: by then Fast DDS has met (and, after their lease, forgotten)
    // the dozens of short-lived flightctl participants that a swap each brings, and its pools
    // have reached their size; what grows after that grows with the swaps.
    if (i == 99) {
      rss_warm = proc_value("VmRSS");
      fds_warm = open_fds();
      maps_warm = plugin_mappings();
    }
  }
  EXPECT_EQ(switched, 200) << log("flightd");
  const long rss_end = proc_value("VmRSS"), fds_end = open_fds(), maps_end = plugin_mappings();
  std::printf("flightd after 100 swaps: RSS %ld kB, %ld fds, %ld plugin mappings; after 200: RSS %ld kB, %ld fds, %ld plugin mappings\n",
              rss_warm, fds_warm, maps_warm, rss_end, fds_end, maps_end);
  EXPECT_LE(fds_end, fds_warm);
  // A library dlopen()ed per swap and never closed would add mappings every time.
  EXPECT_LE(maps_end, maps_warm);
  // RSS is a coarse check, for a gross leak only: it also carries the allocator's and Fast DDS's
  // churn from 100 flightctl clients (with memory locked, every page flightd ever mapped stays
  // resident). Measured: +6.7 MB over swaps 20..200 in an earlier CI run; -5.8 and +8.8 MB over
  // swaps 100..200 in two runs of one day (others passed a 6 MB bound). So the bound is 20 MB
  // (200 kB a swap), well outside that spread. The instance count and the mappings are the exact
  // checks.
  EXPECT_LT(rss_end - rss_warm, 20480) << "RSS grew from " << rss_warm << " to " << rss_end << " kB";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto p = json_of({"--json", "plugins"});
  EXPECT_LE(p["loaded"].size(), 2u) << p.dump(2);  // the active one and the warm one
  ASSERT_NO_FATAL_FAILURE(expect_flying_on("pid_cascade"));
}
