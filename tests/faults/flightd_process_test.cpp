// Faults: the real flightd binary against bad configuration and bad plugins. It must stop with the
// documented exit code (2 config, 3 plugin) and a message that says what is wrong, and with
// --stay-up-on-plugin-error it must stay up without a controller and stop cleanly on SIGTERM.
// Started well, in real time, only its control thread may be SCHED_FIFO.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "fault_util.hpp"
#include "test_domain.hpp"

extern char** environ;

namespace fs = std::filesystem;
using flight::faults::contains;
using flight::faults::TempDir;
using flight::faults::write_file;

namespace {

const std::string kFlightd = FLIGHTD_BIN;
const std::string kModel = std::string(FLIGHT_SOURCE_DIR) + "/deploy/models/quadrotor.yaml";
const std::string kFaultDir = FLIGHT_FAULT_PLUGIN_DIR;

// A DDS domain no other test on this machine uses at the same time.
int test_domain() { return flight::test::leased_domain(90, 149); }

// One flightd process; killed (SIGKILL) if still running when the test ends.
class Flightd {
 public:
  Flightd(const std::vector<std::string>& args, const std::string& log_path) : log_(log_path) {
    std::vector<std::string> argv = {kFlightd};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);

    // The environment, with our own FLIGHT_DOMAIN_ID.
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e)
      if (std::strncmp(*e, "FLIGHT_DOMAIN_ID=", 17) != 0) env.emplace_back(*e);
    env.push_back("FLIGHT_DOMAIN_ID=" + std::to_string(test_domain()));
    std::vector<char*> cenv;
    for (auto& e : env) cenv.push_back(e.data());
    cenv.push_back(nullptr);

    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    const int rc = posix_spawn(&pid_, kFlightd.c_str(), &fa, nullptr, cargv.data(), cenv.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      spawn_error_ = std::strerror(rc);
      pid_ = -1;
    }
  }
  ~Flightd() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  Flightd(const Flightd&) = delete;
  Flightd& operator=(const Flightd&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] const std::string& spawn_error() const { return spawn_error_; }

  // Waits up to timeout for the process to end. True if it ended (status in exit_code()).
  bool wait(std::chrono::milliseconds timeout) {
    if (!started()) return false;
    if (done_) return true;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        done_ = true;
        exit_code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        return true;
      }
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  [[nodiscard]] bool running() { return started() && !wait(std::chrono::milliseconds(0)); }
  bool signal(int sig) { return running() && ::kill(pid_, sig) == 0; }
  [[nodiscard]] int exit_code() const { return exit_code_; }
  [[nodiscard]] std::string output() const { return flight::faults::read_file(log_); }

 private:
  std::string log_;
  pid_t pid_ = -1;
  bool done_ = false;
  int exit_code_ = -1;
  std::string spawn_error_;
};

struct RunResult {
  bool ended = false;
  int exit_code = -1;
  std::string output;
};

class FlightdProcess : public ::testing::Test {
 protected:
  // A config that would be valid apart from what the caller puts in `plugin` and `extra`.
  std::string config(const std::string& plugin_block, const std::string& extra = "",
                     const std::string& rate = "500") const {
    return "vehicle_model: " + kModel + "\n" +
           "loop_rate_hz: " + rate + "\n"
           "time_mode: realtime\n"
           "status_rate_hz: 5\n"
           "rt:\n"
           "  priority: 10\n"
           "  cpu: -1\n"
           "  lock_memory: false\n" +
           plugin_block +
           "failsafe:\n"
           "  estimate_timeout_s: 0.1\n"
           "  descent_s: 3.0\n" +
           extra;
  }
  std::string plugin_block(const std::string& path, const std::string& plugin_dir) const {
    return "plugin:\n  path: " + path + "\n" + (plugin_dir.empty() ? "" : "  dir: " + plugin_dir + "\n");
  }
  std::string write_config(const std::string& text, const std::string& name = "flightd.yaml") const {
    const auto path = dir_.file(name);
    write_file(path, text);
    return path;
  }

  // Runs flightd to the end (at most timeout); a process still running then is a failure.
  // stop_after > 0: a run that is expected to fail at start-up but might wrongly start flying is
  // sent SIGTERM after that long (and the test then sees exit code 0 instead of a hang).
  RunResult run_flightd(const std::vector<std::string>& args, std::chrono::milliseconds timeout = std::chrono::seconds(30),
                        std::chrono::milliseconds stop_after = std::chrono::milliseconds(0)) {
    Flightd p(args, dir_.file("out.txt"));
    RunResult r;
    EXPECT_TRUE(p.started()) << "cannot start " << kFlightd << ": " << p.spawn_error();
    if (!p.started()) return r;
    if (stop_after.count() > 0 && !p.wait(stop_after)) {
      p.signal(SIGTERM);
      timeout = std::chrono::seconds(10);
    }
    r.ended = p.wait(timeout);
    r.exit_code = p.exit_code();
    r.output = p.output();
    EXPECT_TRUE(r.ended) << "flightd still running after " << timeout.count() << " ms; output:\n" << r.output;
    return r;
  }

  TempDir dir_;
};

TEST_F(FlightdProcess, MissingConfigFileExitsWithConfigError) {
  const auto r = run_flightd({"-c", dir_.file("no_such_config.yaml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "cannot read config"));
  EXPECT_TRUE(contains(r.output, "no_such_config.yaml"));
}

TEST_F(FlightdProcess, MalformedYamlExitsWithConfigError) {
  const auto path = write_config("vehicle_model: [unclosed, sequence\nloop_rate_hz: 500\n");
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "not valid YAML"));
}

TEST_F(FlightdProcess, UnknownKeyExitsAndNamesTheKey) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""), "loop_rate_hzz: 400\n"));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "unknown key"));
  EXPECT_TRUE(contains(r.output, "loop_rate_hzz"));
}

TEST_F(FlightdProcess, LoopRateOutOfRangeExitsWithConfigError) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""), "", "5"));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "loop_rate_hz"));
}

TEST_F(FlightdProcess, ValueOfTheWrongTypeExitsWithConfigError) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""), "", "fast"));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "flightd.yaml"));
}

TEST_F(FlightdProcess, EmptyConfigExitsWithConfigError) {
  const auto r = run_flightd({"-c", write_config("")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "mapping"));
}

TEST_F(FlightdProcess, ConfigThatIsADirectoryExitsWithConfigError) {
  // A path that opens but cannot be read: an error message and exit 2, not an uncaught exception.
  const auto r = run_flightd({"-c", dir_.path().string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, dir_.path().string()));
  EXPECT_FALSE(contains(r.output, "terminate called")) << "died of an uncaught exception";
}

TEST_F(FlightdProcess, MissingVehicleModelExitsWithConfigError) {
  auto text = config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""));
  text.replace(text.find(kModel), kModel.size(), dir_.file("no_such_model.yaml"));
  const auto r = run_flightd({"-c", write_config(text)});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "no_such_model.yaml"));
}

TEST_F(FlightdProcess, MissingParamsFileExitsWithConfigError) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")));
  const auto r = run_flightd({"-c", path, "--params", dir_.file("no_such_params.yaml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "no_such_params.yaml"));
}

TEST_F(FlightdProcess, ParamsFileThatIsADirectoryExitsWithConfigError) {
  // Unreadable params must not silently become "no params" (the plugin's defaults).
  fs::create_directories(dir_.path() / "params.yaml");
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")));
  const auto r = run_flightd({"-c", path, "--params", dir_.file("params.yaml")},
                             std::chrono::seconds(30), /*stop_after=*/std::chrono::seconds(3));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "params.yaml"));
}

// Issue 19: params are checked against the plugin's params.yaml before create(); flightd does not
// start on params it would have ignored or flown.
TEST_F(FlightdProcess, ParamsTheSchemaRefusesExitWithPluginError) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")));
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"rate: {kp: 1e6}\n", "rate.kp = 1e+06 is outside [0.1, 200] 1/s"},
      {"position: {kpp: 0.9}\n", "unknown key position.kpp (did you mean position.kp?)"},
      {"root:$6$salt$hash:19700:0:99999:7:::\n", "is not a parameter name"}};
  for (const auto& [params, why] : refused) {
    write_file(dir_.file("params.yaml"), params);
    const auto r = run_flightd({"-c", path, "--params", dir_.file("params.yaml")});
    EXPECT_EQ(r.exit_code, 3) << params << r.output;
    EXPECT_TRUE(contains(r.output, why)) << params;
  }
  // plugin.params in the config file are checked the same way.
  const auto cfg = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "") + "  params: {posiiton: {kp: 1}}\n"),
                                "typo.yaml");
  const auto r = run_flightd({"-c", cfg});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "unknown key posiiton (did you mean position?)"));
}

TEST_F(FlightdProcess, MissingPluginExitsWithPluginError) {
  const auto path = write_config(config(plugin_block(dir_.file("plugins/missing.so"), dir_.file("plugins"))));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "does not exist"));
  EXPECT_TRUE(contains(r.output, "missing.so"));
}

TEST_F(FlightdProcess, WrongAbiPluginExitsWithPluginError) {
  const auto path = write_config(config(plugin_block(kFaultDir + "/bad_abi.so", kFaultDir)));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "ABI"));
}

TEST_F(FlightdProcess, PluginOutsideItsDirectoryExitsWithPluginError) {
  // The real pid_cascade.so, but plugin.dir says plugins come from the fault plugin directory.
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), kFaultDir)));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "outside the plugin directory"));
}

TEST_F(FlightdProcess, StaysUpWithoutPluginWhenAskedAndStopsOnSigterm) {
  const auto path = write_config(config(plugin_block(dir_.file("plugins/missing.so"), dir_.file("plugins"))));
  Flightd p({"-c", path, "--stay-up-on-plugin-error"}, dir_.file("out.txt"));
  ASSERT_TRUE(p.started()) << p.spawn_error();
  const bool ended_early = p.wait(std::chrono::milliseconds(1500));
  ASSERT_FALSE(ended_early) << "flightd exited with " << p.exit_code() << " although asked to stay up; output:\n"
                            << p.output();
  // Send SIGTERM only once it is serving (its handler is installed just before this line), so that a
  // slow start on a loaded machine cannot turn the test into a kill by the default action.
  const auto serving_by = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (!contains(p.output(), "running at") && std::chrono::steady_clock::now() < serving_by && p.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(contains(p.output(), "running at")) << "flightd never reported that it is running";
  ASSERT_TRUE(p.signal(SIGTERM));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(p.wait(std::chrono::seconds(5))) << "flightd did not stop within 5 s of SIGTERM; output:\n" << p.output();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(p.exit_code(), 0) << p.output();
  const auto out = p.output();
  EXPECT_TRUE(contains(out, "does not exist"));
  EXPECT_TRUE(contains(out, "without a controller"));
  RecordProperty("sigterm_to_exit_s", std::to_string(took));
}

// The threads of a running process: name (comm), scheduling policy, and the CPUs it may run on.
struct ThreadInfo {
  std::string name;
  int policy = -1;
  int priority = 0;
  std::vector<int> cpus;
};
std::map<pid_t, ThreadInfo> threads_of(pid_t pid) {
  std::map<pid_t, ThreadInfo> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    const pid_t tid = std::stoi(entry.path().filename().string());
    ThreadInfo t;
    t.name = flight::faults::read_file((entry.path() / "comm").string());
    if (!t.name.empty() && t.name.back() == '\n') t.name.pop_back();
    t.policy = sched_getscheduler(tid);
    sched_param sp{};
    if (sched_getparam(tid, &sp) == 0) t.priority = sp.sched_priority;
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(tid, sizeof set, &set) == 0)
      for (int c = 0; c < CPU_SETSIZE; ++c)
        if (CPU_ISSET(c, &set)) t.cpus.push_back(c);
    out[tid] = t;
  }
  return out;
}

TEST_F(FlightdProcess, InRealTimeTheControlThreadIsAboveTheRestAndThePublisherSharesItsCpu) {
  // The last CPU, as a vehicle would keep one core for the loop.
  const int cpu = std::max(0, static_cast<int>(std::thread::hardware_concurrency()) - 1);
  std::string text = config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""));
  const std::string any_cpu = "  cpu: -1\n";
  text.replace(text.find(any_cpu), any_cpu.size(), "  cpu: " + std::to_string(cpu) + "\n");
  const std::string priority = "  priority: 10\n";
  ASSERT_NE(text.find(priority), std::string::npos);
  text.replace(text.find(priority), priority.size(), priority + "  dds_priority: 5\n");
  Flightd p({"-c", write_config(text)}, dir_.file("out.txt"));
  ASSERT_TRUE(p.started()) << p.spawn_error();
  const auto by = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!(contains(p.output(), "publisher thread:") && contains(p.output(), "control thread:")) &&
         std::chrono::steady_clock::now() < by && p.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(p.running()) << p.output();
  ASSERT_TRUE(contains(p.output(), "publisher thread: on CPU " + std::to_string(cpu)));
  const bool privileged = geteuid() == 0;
  const auto threads = threads_of(p.pid());
  ASSERT_GT(threads.size(), 3u) << "fewer threads than DDS alone starts";
  int control = 0, publisher = 0;
  for (const auto& [tid, t] : threads) {
    if (t.name == "flightd-control") {
      ++control;
      EXPECT_EQ(t.policy, privileged ? SCHED_FIFO : SCHED_OTHER) << p.output();
      EXPECT_EQ(t.cpus, std::vector<int>{cpu});
      EXPECT_EQ(t.priority, privileged ? 10 : 0);
    } else if (t.name == "flightd-publish") {
      ++publisher;
      EXPECT_EQ(t.policy, privileged ? SCHED_FIFO : SCHED_OTHER);
      EXPECT_EQ(t.priority, privileged ? 5 : 0);
      EXPECT_EQ(t.cpus, std::vector<int>{cpu});
    } else if (t.name == "flightd-plugins") {
      // Loads and vets plugins, whose code must not run at real-time priority.
      EXPECT_EQ(t.policy, SCHED_OTHER);
    } else {
      // DDS, logging, the service thread: below the control thread, at rt.dds_priority (set here;
      // the default leaves them SCHED_OTHER).
      EXPECT_EQ(t.policy, privileged ? SCHED_FIFO : SCHED_OTHER) << "thread " << tid << " (" << t.name << ")";
      EXPECT_EQ(t.priority, privileged ? 5 : 0) << "thread " << tid << " (" << t.name << ")";
    }
  }
  EXPECT_EQ(control, 1);
  EXPECT_EQ(publisher, 1);
  ASSERT_TRUE(p.signal(SIGTERM));
  ASSERT_TRUE(p.wait(std::chrono::seconds(10))) << p.output();
  EXPECT_EQ(p.exit_code(), 0) << p.output();
}

}  // namespace

// A plugin that calls exit(0) must not end flightd with status 0: a service manager takes that
// for a clean stop and does not restart (Restart=on-failure).
TEST_F(FlightdProcess, APluginThatCallsExitInCreateIsNotAZeroExit) {
  const auto path = write_config(config(plugin_block(kFaultDir + "/exit_create.so", "")));
  const auto r = run_flightd({"-c", path});
  EXPECT_EQ(r.exit_code, 70) << r.output;
  EXPECT_TRUE(contains(r.output, "exit() was called from inside flightd"));
}

// Command-line values are checked, never replaced by a default.
TEST_F(FlightdProcess, InvalidCommandLineValuesAreRefused) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")));
  for (const auto& [flag, value, says] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"--rate", "0", "--rate must be in [10, 2000]"},
           {"--rate", "nan", "--rate"},
           {"--rate", "1e9", "--rate must be in [10, 2000]"},
           {"--domain", "-1", "--domain must be in [0, 232]"},
           {"--domain", "233", "--domain must be in [0, 232]"},
           {"--log-level", "banana", "--log-level"}}) {
    SCOPED_TRACE(flag + " " + value);
    const auto r = run_flightd({"-c", path, flag, value}, std::chrono::seconds(30), std::chrono::seconds(10));
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_TRUE(contains(r.output, says));
  }
}

TEST_F(FlightdProcess, AConfigThatWouldKeepFlyingAFrozenEstimateIsRefused) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")) +
                                 "watchdog:\n  max_slow_steps: 3\n");
  EXPECT_EQ(run_flightd({"-c", path}, std::chrono::seconds(30), std::chrono::seconds(5)).exit_code, 0)
      << "a valid config: runs until SIGTERM";
  std::string text = config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), ""));
  text.replace(text.find("estimate_timeout_s: 0.1"), 23, "estimate_timeout_s: 1e9");
  const auto r = run_flightd({"-c", write_config(text, "frozen.yaml")});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "failsafe.estimate_timeout_s must be in [0.005, 1]"));
}

// One vehicle, one controller: a second flightd on the same vehicle's topics stands down, says
// why, and exits with its own code; the first flies on.
TEST_F(FlightdProcess, ASecondFlightdForTheSameVehicleStandsDown) {
  const auto path = write_config(config(plugin_block(std::string(FLIGHT_PID_CASCADE_SO), "")));
  Flightd first({"-c", path}, dir_.file("first.txt"));
  ASSERT_TRUE(first.started()) << first.spawn_error();
  const auto serving_by = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (!contains(first.output(), "running at") && std::chrono::steady_clock::now() < serving_by && first.running())
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(contains(first.output(), "running at")) << first.output();
  Flightd second({"-c", path}, dir_.file("second.txt"));
  ASSERT_TRUE(second.started()) << second.spawn_error();
  ASSERT_TRUE(second.wait(std::chrono::seconds(20))) << "the second flightd kept running:\n" << second.output();
  EXPECT_EQ(second.exit_code(), 5) << second.output();
  EXPECT_TRUE(contains(second.output(), "another flightd controls this vehicle"));
  EXPECT_TRUE(first.running()) << first.output();
  // The first heard of it (its status reader saw the second's status before it stood down, or not:
  // it may have stood down on the first status it heard). Either way the first is unharmed.
  ASSERT_TRUE(first.signal(SIGTERM));
  ASSERT_TRUE(first.wait(std::chrono::seconds(10)));
  EXPECT_EQ(first.exit_code(), 0) << first.output();
}
