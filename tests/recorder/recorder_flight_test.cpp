// flight-recorder beside a lockstep flight: everything published is in the file, in order and
// once (a step the simulator sends again is recorded once); a recorder killed with SIGKILL, or
// one whose disk fills up, leaves a file whose complete chunks `recover` keeps, and the flight
// goes on without it.
#include <gtest/gtest.h>

#include <signal.h>
#include <fcntl.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "flight/rec/mcap_reader.hpp"
#include "recording_tools.hpp"
#include "topic_table.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;
using flight::rec::McapReader;

namespace {

const std::string kBin = std::string(FLIGHT_BINARY_DIR) + "/bin/";
const std::string kMission = std::string(FLIGHT_SOURCE_DIR) + "/tests/recorder/short_mission.yaml";

std::string work_dir(const std::string& name) {
  const auto d = fs::temp_directory_path() / ("flight-recorder-test-" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

int wait_exit(pid_t pid, double timeout_s) {
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

std::map<std::string, std::vector<flight::recorder::Columns>> decode_all(const McapReader& r) {
  std::map<std::string, std::vector<flight::recorder::Columns>> out;
  for (const auto& m : r.messages()) {
    const auto& topic = r.channels().at(m.channel_id).topic;
    const auto* t = flight::recorder::find_topic(topic);
    if (!t) continue;
    flight::recorder::Columns c;
    EXPECT_TRUE(t->decode(m.data.data(), m.data.size(), c)) << topic;
    out[topic].push_back(std::move(c));
  }
  return out;
}

std::string column(const flight::recorder::Columns& c, const std::string& name) {
  for (size_t i = 0; i < c.names.size(); ++i)
    if (c.names[i] == name) return c.values[i];
  return {};
}

// Complete Chunk records in a possibly cut-off file, counted by walking record lengths.
size_t complete_chunks(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  const std::vector<uint8_t> b{std::istreambuf_iterator<char>(f), {}};
  size_t n = 0, at = 8;
  while (at + 9 <= b.size()) {
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(b[at + 1 + static_cast<size_t>(i)]) << (8 * i);
    if (len > b.size() - at - 9) break;
    if (b[at] == 0x06) ++n;
    at += 9 + len;
  }
  return n;
}

std::string metadata_value(const McapReader& r, const std::string& record, const std::string& key) {
  for (const auto& m : r.metadata())
    if (m.name == record && m.values.count(key)) return m.values.at(key);
  return {};
}

// The lockstep streams: one message per step, each step once, in step order; seq without gaps.
void expect_every_step_once(const std::map<std::string, std::vector<flight::recorder::Columns>>& topics) {
  for (const char* t : {"flight/imu_sample", "flight/mocap_pose", "flight/state_estimate", "flight/plant_truth"}) {
    ASSERT_TRUE(topics.count(t)) << t;
    const auto& rows = topics.at(t);
    for (size_t i = 1; i < rows.size(); ++i)
      ASSERT_EQ(std::stoull(column(rows[i], "step")), std::stoull(column(rows[i - 1], "step")) + 1) << t << " row " << i;
  }
  // seq counts every message its writer sent: no gap within the recording.
  // (mocap numbers its samples, not its per-step messages; motor feedback and status are
  // best-effort or volatile even in lockstep.)
  for (const char* t : {"flight/imu_sample", "flight/state_estimate", "flight/setpoint", "flight/plant_truth",
                        "flight/actuator_command"}) {
    ASSERT_TRUE(topics.count(t)) << t;
    const auto& rows = topics.at(t);
    // flightd's last ActuatorCommand is the motors-off command of its shutdown, numbered apart.
    const size_t n = std::string(t) == "flight/actuator_command" && rows.size() > 1 ? rows.size() - 1 : rows.size();
    for (size_t i = 1; i < n; ++i)
      ASSERT_EQ(std::stoull(column(rows[i], "seq")), std::stoull(column(rows[i - 1], "seq")) + 1) << t << " row " << i;
  }
}

// flight-sitl --lockstep --record on the short mission, with `env` (NAME=VALUE) set for it and
// the processes it starts; its exit code, or -1 on a timeout.
int fly_recorded(const std::string& dir, const std::string& file, const std::vector<std::string>& env = {},
                 const std::vector<std::string>& extra = {}) {
  for (const auto& kv : env) setenv(kv.substr(0, kv.find('=')).c_str(), kv.substr(kv.find('=') + 1).c_str(), 1);
  std::vector<std::string> argv = {kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--record", file,
                                   "--json", dir + "/summary.json", "--run-dir", dir + "/run"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const pid_t sitl = flight::test::spawn(argv, dir + "/sitl.log");
  for (const auto& kv : env) unsetenv(kv.substr(0, kv.find('=')).c_str());
  return sitl > 0 ? wait_exit(sitl, 240) : -1;
}

// The topics of the lockstep streams: one message per step, reliable, kept until acknowledged.
const std::vector<std::string> kLockstepStreams = {"flight/imu_sample", "flight/mocap_pose", "flight/state_estimate",
                                                   "flight/setpoint", "flight/plant_truth", "flight/actuator_command"};

// A small tmpfs that fills up, unmounted whatever the test's outcome.
struct SmallDisk {
  std::string dir;
  bool mounted = false;
  SmallDisk(const std::string& at, const char* size) : dir(at) {
    fs::create_directories(dir);
    mounted = mount("flight-recorder-test", dir.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted) umount2(dir.c_str(), MNT_DETACH);
  }
};

}  // namespace

TEST(RecorderFlight, LockstepFlightIsRecordedCompletelyAndInOrder) {
  const auto dir = work_dir("lockstep");
  const auto file = dir + "/flight.mcap";
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--record", file,
                                          "--json", dir + "/summary.json", "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  ASSERT_GT(sitl, 0);
  ASSERT_EQ(wait_exit(sitl, 240), 0) << flight::test::slurp(dir + "/sitl.log") << flight::test::slurp(dir + "/run/flight-recorder.log");
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  EXPECT_TRUE(r.has_summary());
  const auto topics = decode_all(r);
  // Every type the flight publishes is in the file.
  for (const char* t : {"flight/imu_sample", "flight/mocap_pose", "flight/state_estimate", "flight/setpoint", "flight/plant_truth",
                        "flight/actuator_command", "flight/motor_feedback", "flight/controller_status"})
    EXPECT_GT(topics.count(t) ? topics.at(t).size() : 0u, 0u) << t;
  // flight-sitl counted the PlantTruth samples it received; the recorder must hold the same.
  ASSERT_TRUE(topics.count("flight/plant_truth"));
  EXPECT_EQ(topics.at("flight/plant_truth").size(), summary["truth_samples"].get<size_t>());
  // A step the simulator sent again (a command 500 ms late, which a loaded machine can cause)
  // is recorded once: the recorder drops the repeat and says how many it dropped.
  expect_every_step_once(topics);
  EXPECT_FALSE(metadata_value(r, "recorder_stats", "repeats_dropped").empty());
  EXPECT_EQ(metadata_value(r, "recorder_stats", "queue_dropped"), "0");
  // Nothing missing, and flight-sitl's check of the file agrees.
  EXPECT_EQ(metadata_value(r, "recorder_stats", "gaps"), "0");
  EXPECT_EQ(metadata_value(r, "recorder_stats", "lost"), "0");
  EXPECT_TRUE(summary["ok"].get<bool>()) << summary["failure"];
  EXPECT_TRUE(summary["recording"]["complete"].get<bool>()) << summary["recording"].dump(1);
  // Lockstep log time is simulated time: a lockstep stream's message is logged at its own
  // stamp, the others at the newest simulated time seen when they came; each channel in order.
  const uint16_t truth_ch = [&] {
    for (const auto& [id, c] : r.channels())
      if (c.topic == "flight/plant_truth") return id;
    return uint16_t{0xFFFF};
  }();
  std::map<uint16_t, uint64_t> last_of;
  uint64_t last_log = 0, last_truth_stamp = 0;
  for (const auto& m : r.messages()) {
    ASSERT_GE(m.log_time, last_of[m.channel_id]) << r.channels().at(m.channel_id).topic;
    last_of[m.channel_id] = m.log_time;
    last_log = std::max(last_log, m.log_time);
    if (m.channel_id == truth_ch) {
      EXPECT_EQ(m.log_time, m.publish_time);
      last_truth_stamp = m.publish_time;
    }
  }
  EXPECT_EQ(last_log, last_truth_stamp);  // nothing logged after the last step's time
  EXPECT_LT(last_log, 60'000'000'000ull);  // simulated seconds, not CLOCK_MONOTONIC's uptime
  EXPECT_NE(metadata_value(r, "flight", "log_time").find("simulated"), std::string::npos);
  bool has_model = false;
  for (const auto& m : r.metadata()) has_model = has_model || (m.name == "vehicle_model" && !m.values.at("text").empty());
  EXPECT_TRUE(has_model);
}

TEST(RecorderFlight, AStepSentAgainIsRecordedOnce) {
  // flight-sim throws away the command of step 300 as if it were lost: after 500 ms it sends the
  // step again, and mocap, the estimator and flightd answer it again with the same messages.
  const auto dir = work_dir("resend");
  const auto file = dir + "/flight.mcap";
  setenv("FLIGHT_SIM_DROP_COMMAND_OF_STEP", "300", 1);
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--record", file,
                                          "--json", dir + "/summary.json", "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  unsetenv("FLIGHT_SIM_DROP_COMMAND_OF_STEP");
  ASSERT_GT(sitl, 0);
  ASSERT_EQ(wait_exit(sitl, 240), 0) << flight::test::slurp(dir + "/sitl.log") << flight::test::slurp(dir + "/run/flight-recorder.log");
  const auto sim_log = flight::test::slurp(dir + "/run/flight-sim.log");
  ASSERT_NE(sim_log.find("no command for step 300"), std::string::npos) << sim_log;
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  const auto topics = decode_all(r);
  expect_every_step_once(topics);
  // The sim's truth and IMU of step 300 came twice, and so did the answers to them.
  const auto repeats = metadata_value(r, "recorder_stats", "repeats_dropped");
  ASSERT_FALSE(repeats.empty());
  EXPECT_GE(std::stoull(repeats), 4u) << flight::test::slurp(dir + "/run/flight-recorder.log");
  EXPECT_NE(flight::test::slurp(dir + "/run/flight-recorder.log").find("repeated lockstep messages"), std::string::npos);
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  EXPECT_EQ(topics.at("flight/plant_truth").size(), summary["truth_samples"].get<size_t>());
  // flightd's second answer is a message of its own (the next seq), so it is recorded: the same
  // command, stamped the same, numbered apart.
  std::vector<const flight::recorder::Columns*> for_300;
  for (const auto& c : topics.at("flight/actuator_command"))
    if (column(c, "step") == "300") for_300.push_back(&c);
  ASSERT_EQ(for_300.size(), 2u);
  EXPECT_EQ(column(*for_300[0], "stamp_ns"), column(*for_300[1], "stamp_ns"));
  EXPECT_EQ(column(*for_300[0], "rotor_speed_radps_0"), column(*for_300[1], "rotor_speed_radps_0"));
  EXPECT_EQ(std::stoull(column(*for_300[1], "seq")), std::stoull(column(*for_300[0], "seq")) + 1);
}

TEST(RecorderFlight, AStartThatStalledIsMadeAgainAndRecordedOnce) {
  // flight-sim reports its first start as stalled (as when two participants never match): every
  // process, the recorder too, is started again, and the file holds the second start alone.
  const auto dir = work_dir("stalled");
  const auto file = dir + "/flight.mcap";
  const auto marker = dir + "/stalled-once";
  setenv("FLIGHT_SIM_STALL_FIRST_START", marker.c_str(), 1);
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--record", file,
                                          "--json", dir + "/summary.json", "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  unsetenv("FLIGHT_SIM_STALL_FIRST_START");
  ASSERT_GT(sitl, 0);
  ASSERT_EQ(wait_exit(sitl, 240), 0) << flight::test::slurp(dir + "/sitl.log");
  const auto out = flight::test::slurp(dir + "/sitl.log");
  EXPECT_NE(out.find("did not get going (start 1 of 3)"), std::string::npos) << out;
  // The stalled start's logs are kept beside the new ones.
  EXPECT_NE(flight::test::slurp(dir + "/run/flight-sim.log.stalled-1").find("reported as stalled"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir + "/run/flightd.log.stalled-1"));
  EXPECT_EQ(flight::test::slurp(dir + "/run/flight-sim.log").find("reported as stalled"), std::string::npos);
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["ok"].get<bool>());
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  const auto topics = decode_all(r);
  expect_every_step_once(topics);
  ASSERT_TRUE(topics.count("flight/plant_truth"));
  EXPECT_EQ(topics.at("flight/plant_truth").size(), summary["truth_samples"].get<size_t>());
}

TEST(RecorderFlight, DiskFullMidFlightIsAClearErrorTheFlightGoesOnAndTheFileRecovers) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const auto dir = work_dir("diskfull");
  SmallDisk disk(dir + "/small", "64m");
  ASSERT_TRUE(disk.mounted) << "mount tmpfs: " << std::strerror(errno);
  const auto file = disk.dir + "/flight.mcap";
  const std::string domain = std::to_string(flight::test::leased_domain(150, 199));
  const pid_t rec = flight::test::spawn({kBin + "flight-recorder", "record", "--out", file, "--lockstep", "--compression", "none",
                                         "--chunk-seconds", "0.25", "--domain", domain},
                                        dir + "/recorder.log");
  ASSERT_GT(rec, 0);
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--domain", domain,
                                          "--json", dir + "/summary.json", "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  ASSERT_GT(sitl, 0);
  // The disk fills at a moment the test chooses, not when discovery happens to be done: once
  // every lockstep stream is in the file. A recorder that matched a writer late still gets its
  // history (transient-local, keep-all), but later in the file; a disk that filled on its own
  // could cut the file before that. Until then the simulator (the flight's clock) runs in short
  // slices with pauses between, so that the flight cannot end while discovery is still going on
  // however slow the machine; then, paused, the disk is filled to the last byte.
  const auto t0 = std::chrono::steady_clock::now();
  auto waited = [&] { return std::chrono::steady_clock::now() - t0 > std::chrono::seconds(120); };
  pid_t sim = -1;
  while (sim <= 0 && !waited() && waitpid(sitl, nullptr, WNOHANG) == 0) {
    sim = flight::test::child_named(sitl, "flight-sim");
    if (sim <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_GT(sim, 0) << flight::test::slurp(dir + "/sitl.log");
  // A failed assertion below leaves the simulator running, not stopped for ever.
  struct Resume {
    pid_t pid;
    ~Resume() { kill(pid, SIGCONT); }
  } resume{sim};
  ASSERT_EQ(kill(sim, SIGSTOP), 0);
  bool all_in = false;
  while (!all_in && !waited()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    McapReader cut;
    if (complete_chunks(file) >= 2 && cut.open(file, {.allow_truncated = true}).empty()) {
      std::set<std::string> seen;
      for (const auto& m : cut.messages()) seen.insert(cut.channels().at(m.channel_id).topic);
      all_in = std::all_of(kLockstepStreams.begin(), kLockstepStreams.end(), [&](const std::string& t) { return seen.count(t) > 0; });
    }
    if (all_in) break;
    kill(sim, SIGCONT);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    kill(sim, SIGSTOP);
  }
  ASSERT_TRUE(all_in) << "the recorder never held every lockstep stream\n" << flight::test::slurp(dir + "/recorder.log");
  // SIGSTOP is asynchronous: the simulator is stopped once /proc says so.
  while (flight::test::process_state(sim) != 'T' && !waited()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  {
    const int fd = open((disk.dir + "/filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0) << std::strerror(errno);
    const std::vector<char> block(4096, 0);
    while (write(fd, block.data(), block.size()) > 0) {
    }
    EXPECT_EQ(errno, ENOSPC);
    close(fd);
  }
  ASSERT_EQ(kill(sim, SIGCONT), 0);
  const int rec_rc = wait_exit(rec, 120);
  const int sitl_rc = wait_exit(sitl, 240);
  const auto rec_log = flight::test::slurp(dir + "/recorder.log");
  EXPECT_EQ(rec_rc, 5) << rec_log;
  EXPECT_NE(rec_log.find("No space left on device"), std::string::npos) << rec_log;
  EXPECT_NE(rec_log.find("recover"), std::string::npos) << rec_log;
  // The flight did not wait for the recorder: it flew its whole mission.
  EXPECT_EQ(sitl_rc, 0) << flight::test::slurp(dir + "/sitl.log");
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["ok"].get<bool>());
  // Take-off and hover are 4 s (2000 steps at 500 Hz); the flight ends at the touch-down's disarm.
  EXPECT_GT(summary["truth_samples"].get<size_t>(), 2500u);

  const size_t on_disk = complete_chunks(file);
  ASSERT_GE(on_disk, 2u) << rec_log;
  const pid_t rcv = flight::test::spawn({kBin + "flight-recorder", "recover", file, dir + "/recovered.mcap"}, dir + "/recover.log");
  ASSERT_EQ(wait_exit(rcv, 60), 0) << flight::test::slurp(dir + "/recover.log");
  McapReader r;
  ASSERT_EQ(r.open(dir + "/recovered.mcap"), "");
  EXPECT_EQ(r.chunks().size(), on_disk);
  McapReader cut;
  ASSERT_EQ(cut.open(file, {.allow_truncated = true}), "");
  ASSERT_EQ(r.messages().size(), cut.messages().size());
  for (size_t i = 0; i < r.messages().size(); ++i) ASSERT_EQ(r.messages()[i].data, cut.messages()[i].data) << i;
  // What is kept is the flight's start, every step of it.
  expect_every_step_once(decode_all(r));
}

TEST(RecorderFlight, SigkillMidFlightThenRecoverKeepsEveryCompleteChunk) {
  const auto dir = work_dir("sigkill");
  const auto file = dir + "/cut.mcap";
  const std::string domain = std::to_string(flight::test::leased_domain(150, 199));
  setenv("FLIGHT_DOMAIN_ID", domain.c_str(), 1);
  const pid_t rec = flight::test::spawn({kBin + "flight-recorder", "record", "--out", file, "--lockstep", "--chunk-seconds", "0.25",
                                         "--domain", domain},
                                        dir + "/recorder.log");
  ASSERT_GT(rec, 0);
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--mission", kMission, "--domain", domain,
                                          "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  ASSERT_GT(sitl, 0);
  // Kill once a few chunks are on disk, mid-flight.
  const auto t0 = std::chrono::steady_clock::now();
  while (complete_chunks(file) < 4 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  kill(rec, SIGKILL);
  EXPECT_EQ(wait_exit(rec, 10), 128 + SIGKILL);
  kill(sitl, SIGTERM);
  wait_exit(sitl, 30);
  unsetenv("FLIGHT_DOMAIN_ID");

  const size_t on_disk = complete_chunks(file);
  ASSERT_GE(on_disk, 4u) << flight::test::slurp(dir + "/recorder.log");
  McapReader cut;
  EXPECT_NE(cut.open(file), "");  // no footer: refused without allow_truncated
  ASSERT_EQ(cut.open(file, {.allow_truncated = true}), "");
  EXPECT_EQ(cut.chunks().size(), on_disk);

  const pid_t rcv = flight::test::spawn({kBin + "flight-recorder", "recover", file, dir + "/recovered.mcap"}, dir + "/recover.log");
  ASSERT_EQ(wait_exit(rcv, 60), 0) << flight::test::slurp(dir + "/recover.log");
  McapReader r;
  ASSERT_EQ(r.open(dir + "/recovered.mcap"), "");
  EXPECT_TRUE(r.has_summary());
  EXPECT_EQ(r.chunks().size(), on_disk);
  ASSERT_EQ(r.messages().size(), cut.messages().size());
  for (size_t i = 0; i < r.messages().size(); ++i) ASSERT_EQ(r.messages()[i].data, cut.messages()[i].data) << i;
  const auto topics = decode_all(r);
  EXPECT_GT(topics.count("flight/plant_truth") ? topics.at("flight/plant_truth").size() : 0u, 0u);
}

TEST(RecorderFlight, UnwritablePathIsAClearErrorAndNonZeroExit) {
  const auto dir = work_dir("unwritable");
  const pid_t rec = flight::test::spawn({kBin + "flight-recorder", "--out", "/nonexistent-dir/x.mcap"}, dir + "/recorder.log");
  EXPECT_EQ(wait_exit(rec, 30), 5);
  EXPECT_NE(flight::test::slurp(dir + "/recorder.log").find("cannot open for writing"), std::string::npos);
}

TEST(RecorderFlight, MalformedFileGivesAMessageNotACrash) {
  const auto dir = work_dir("malformed");
  {
    std::ofstream f(dir + "/bad.mcap");
    f << "not an mcap file at all";
  }
  for (const char* cmd : {"info", "recover"}) {
    std::vector<std::string> argv = {kBin + "flight-recorder", cmd, dir + "/bad.mcap"};
    if (std::string(cmd) == "recover") argv.push_back(dir + "/out.mcap");
    const pid_t p = flight::test::spawn(argv, dir + "/out.log");
    EXPECT_EQ(wait_exit(p, 30), 1) << cmd;
    EXPECT_NE(flight::test::slurp(dir + "/out.log").find("wrong magic"), std::string::npos) << cmd;
  }
}

TEST(RecorderFlight, AFormationIsRecordedInOneFileEachVehicleUnderItsNamespace) {
  // Three vehicles in one lockstep run: one recorder holds them all, each vehicle's topics under
  // its namespace (v1/flight/plant_truth), every step of every vehicle once; export and flight-fit
  // tell the vehicles apart.
  const auto dir = work_dir("formation");
  const auto file = dir + "/formation.mcap";
  const pid_t sitl = flight::test::spawn({kBin + "flight-sitl", "--lockstep", "-q", "--vehicles", "3", "--spacing", "2",
                                          "--mission", kMission, "--record", file, "--json", dir + "/summary.json",
                                          "--run-dir", dir + "/run"},
                                         dir + "/sitl.log");
  ASSERT_GT(sitl, 0);
  ASSERT_EQ(wait_exit(sitl, 300), 0) << flight::test::slurp(dir + "/sitl.log") << flight::test::slurp(dir + "/run/flight-recorder.log");
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  ASSERT_TRUE(summary["ok"].get<bool>());
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  EXPECT_TRUE(r.has_summary());
  const auto all = decode_all(r);
  for (const auto& [topic, rows] : all) EXPECT_EQ(topic.rfind("flight/", 0), std::string::npos) << "not in a namespace: " << topic;
  const auto& per_vehicle = summary["formation"]["vehicles"];
  ASSERT_EQ(per_vehicle.size(), 3u);
  for (int v = 0; v < 3; ++v) {
    const std::string ns = "v" + std::to_string(v);
    std::map<std::string, std::vector<flight::recorder::Columns>> mine;
    for (const auto& [topic, rows] : all)
      if (topic.rfind(ns + "/", 0) == 0) mine[topic.substr(ns.size() + 1)] = rows;
    expect_every_step_once(mine);
    ASSERT_TRUE(mine.count("flight/plant_truth")) << ns;
    // flight-sitl counted what it received of each vehicle; the file holds the same.
    EXPECT_EQ(mine.at("flight/plant_truth").size(), per_vehicle[static_cast<size_t>(v)]["truth_samples"].get<size_t>()) << ns;
    // The vehicle is where the formation put it: y = v * spacing.
    EXPECT_NEAR(std::stod(column(mine.at("flight/plant_truth").back(), "position_m_1")), 2.0 * v, 0.05) << ns;
  }
  EXPECT_EQ(metadata_value(r, "recorder_stats", "queue_dropped"), "0");

  std::string report;
  ASSERT_EQ(flight::recorder::export_csv(file, dir + "/csv", report), "");
  for (const char* f : {"v0_flight_plant_truth.csv", "v1_flight_plant_truth.csv", "v2_flight_actuator_command.csv"})
    EXPECT_TRUE(fs::exists(dir + "/csv/" + f)) << f << "\n" << report;

  // flight-fit reads one vehicle: it must be told which, and a name not in the file is refused.
  const std::string model = std::string(FLIGHT_SOURCE_DIR) + "/deploy/models/quadrotor.yaml";
  auto fit = [&](std::vector<std::string> extra, const std::string& log) {
    std::vector<std::string> args = {kBin + "flight-fit", file, "--model", model, "--json", dir + "/" + log + ".json"};
    args.insert(args.end(), extra.begin(), extra.end());
    return wait_exit(flight::test::spawn(args, dir + "/" + log + ".log"), 120);
  };
  EXPECT_NE(fit({}, "fit-none"), 0);
  EXPECT_NE(flight::test::slurp(dir + "/fit-none.log").find("choose one with --vehicle"), std::string::npos)
      << flight::test::slurp(dir + "/fit-none.log");
  EXPECT_NE(fit({"--vehicle", "v7"}, "fit-v7"), 0);
  EXPECT_NE(flight::test::slurp(dir + "/fit-v7.log").find("it holds v0, v1, v2"), std::string::npos);
  ASSERT_EQ(fit({"--vehicle", "v2"}, "fit-v2"), 0) << flight::test::slurp(dir + "/fit-v2.log");
  const auto fitted = nlohmann::json::parse(flight::test::slurp(dir + "/fit-v2.json"));
  // The simulated vehicle is the nominal model: nothing is missing.
  EXPECT_EQ(fitted["verdict"], "no_missing_physics") << fitted.dump(1);
}

TEST(RecorderFlight, AGapInAStreamIsFoundReportedAndFailsTheFlight) {
  // Three PlantTruth samples never reach the recorder (as if DDS had dropped them): the writer's
  // numbers jump, the recorder says so in the file, and flight-sitl's result says so.
  const auto dir = work_dir("gap");
  const auto file = dir + "/flight.mcap";
  EXPECT_EQ(fly_recorded(dir, file, {"FLIGHT_RECORDER_LOSE=flight/plant_truth:1000:3"}), 1) << flight::test::slurp(dir + "/sitl.log");
  const auto out = flight::test::slurp(dir + "/sitl.log");
  // (Totals are not asserted: a loaded machine may add a real gap elsewhere, which is reported
  // as well; the injected one must be there, on its topic.)
  EXPECT_NE(out.find("result: FAILED: recording incomplete: "), std::string::npos) << out;
  EXPECT_NE(out.find("flight/plant_truth 3"), std::string::npos) << out;
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  EXPECT_FALSE(summary["ok"].get<bool>());
  EXPECT_TRUE(summary["mission_complete"].get<bool>());  // the flight itself was fine
  const auto& rec = summary["recording"];
  EXPECT_FALSE(rec["complete"].get<bool>());
  EXPECT_GE(rec["gaps"].get<uint64_t>(), 1u);
  EXPECT_GE(rec["lost"].get<uint64_t>(), 3u);
  EXPECT_EQ(rec["topics"]["flight/plant_truth"]["gaps"].get<uint64_t>(), 1u);
  EXPECT_EQ(rec["topics"]["flight/plant_truth"]["lost"].get<uint64_t>(), 3u);
  for (const auto& t : kLockstepStreams)
    if (t != "flight/plant_truth") EXPECT_EQ(rec["topics"][t]["lost"].get<uint64_t>(), 0u) << t;

  McapReader r;
  ASSERT_EQ(r.open(file), "");
  EXPECT_NE(metadata_value(r, "recorder_stats", "gaps"), "0");
  EXPECT_NE(metadata_value(r, "recorder_gaps", "flight/plant_truth").find("gaps=1 lost=3"), std::string::npos);
  const auto topics = decode_all(r);
  // Three fewer, or two if one of the three was a step sent again (a repeat, recorded once).
  EXPECT_LT(topics.at("flight/plant_truth").size(), summary["truth_samples"].get<size_t>());
  EXPECT_GE(topics.at("flight/plant_truth").size() + 3, summary["truth_samples"].get<size_t>());
  std::string report;
  ASSERT_EQ(flight::recorder::info(file, report), "");
  EXPECT_NE(report.find("GAPS: "), std::string::npos) << report;
  EXPECT_NE(report.find(" samples never reached the recorder"), std::string::npos) << report;
  EXPECT_NE(flight::test::slurp(dir + "/run/flight-recorder.log").find("flight/plant_truth: 3 samples lost in 1 gaps"),
            std::string::npos);
}

TEST(RecorderFlight, ARecordingWithoutTheFlightsTailFailsTheFlight) {
  // PlantTruth stops reaching the recorder after 1499 samples: no number jumps, so only
  // flight-sitl, which received every sample itself, can tell.
  const auto dir = work_dir("tail");
  const auto file = dir + "/flight.mcap";
  EXPECT_EQ(fly_recorded(dir, file, {"FLIGHT_RECORDER_LOSE=flight/plant_truth:1500:all"}), 1) << flight::test::slurp(dir + "/sitl.log");
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  EXPECT_TRUE(summary["mission_complete"].get<bool>());
  const auto failure = summary["failure"].get<std::string>();
  EXPECT_EQ(failure.rfind("recording incomplete: ", 0), 0u) << failure;
  EXPECT_NE(failure.find("flight/plant_truth ends"), std::string::npos) << failure;
  // 1499 samples were let through, fewer if a step sent again was among them (recorded once).
  const auto kept = summary["recording"]["topics"]["flight/plant_truth"]["messages"].get<size_t>();
  EXPECT_LE(kept, 1499u);
  EXPECT_GT(kept, 1400u);
  EXPECT_NE(failure.find("flight/plant_truth has " + std::to_string(kept) + " of the " +
                         std::to_string(summary["truth_samples"].get<size_t>()) + " samples flight-sitl received"),
            std::string::npos)
      << failure;
  // Only PlantTruth is short.
  for (const auto& t : kLockstepStreams)
    if (t != "flight/plant_truth") EXPECT_EQ(failure.find(t), std::string::npos) << t << ": " << failure;
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  // What the recorder could not see.
  EXPECT_NE(metadata_value(r, "recorder_gaps", "flight/plant_truth").find("gaps=0 lost=0"), std::string::npos);
}

TEST(RecorderFlight, ShutdownWaitsUntilASlowRecorderHasEverything) {
  // Each delivery to the recorder takes 100 us more: it falls seconds behind the lockstep flight
  // (with ~Participant's own 1.5 s drain it lost the last 0.6 to 4 s of every stream). The
  // publishers, stopped first, wait for its acknowledgments, so every lockstep stream is whole.
  const auto dir = work_dir("slow");
  const auto file = dir + "/flight.mcap";
  const int rc = fly_recorded(dir, file, {"FLIGHT_RECORDER_SLOW_US=100"});
  const auto out = flight::test::slurp(dir + "/sitl.log");
  ASSERT_NE(rc, -1) << out;
  EXPECT_EQ(out.find("did not stop on SIGTERM"), std::string::npos) << out;
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  ASSERT_TRUE(summary["mission_complete"].get<bool>()) << out;
  McapReader r;
  ASSERT_EQ(r.open(file), "");
  const auto topics = decode_all(r);
  ASSERT_TRUE(topics.count("flight/plant_truth"));
  EXPECT_EQ(topics.at("flight/plant_truth").size(), summary["truth_samples"].get<size_t>());
  expect_every_step_once(topics);
  const auto& rec = summary["recording"];
  const double end_s = rec["topics"]["flight/plant_truth"]["last_s"].get<double>();
  for (const auto& t : kLockstepStreams) {
    EXPECT_EQ(rec["topics"][t]["lost"].get<uint64_t>(), 0u) << t;
    EXPECT_NEAR(rec["topics"][t]["last_s"].get<double>(), end_s, 0.01) << t;
  }
  // What a lagging recorder can still lose (ControllerStatus's writer keeps its last 32 only)
  // is not lost silently: the result follows the recording's check.
  EXPECT_EQ(summary["ok"].get<bool>(), rec["complete"].get<bool>()) << rec.dump(1);
  if (!rec["complete"].get<bool>())
    EXPECT_EQ(summary["failure"].get<std::string>().rfind("recording incomplete: ", 0), 0u) << summary["failure"];
}

TEST(RecorderFlight, AFullDiskStopsTheRecordingNotTheFlight) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a small tmpfs needs root";
  const auto dir = work_dir("sitl-diskfull");
  SmallDisk disk(dir + "/small", "256k");
  ASSERT_TRUE(disk.mounted) << "mount tmpfs: " << std::strerror(errno);
  // Uncompressed, so that 256 kB are full in the flight's first simulated second: a recorder
  // seconds behind still fills it mid-flight.
  EXPECT_EQ(fly_recorded(dir, disk.dir + "/flight.mcap", {}, {"--record-compression", "none"}), 1)
      << flight::test::slurp(dir + "/sitl.log");
  const auto out = flight::test::slurp(dir + "/sitl.log");
  EXPECT_NE(out.find("the recording stopped (flight-recorder exited with code 5 during the flight); the flight goes on"),
            std::string::npos)
      << out;
  EXPECT_NE(flight::test::slurp(dir + "/run/flight-recorder.log").find("No space left on device"), std::string::npos);
  const auto summary = nlohmann::json::parse(flight::test::slurp(dir + "/summary.json"));
  // The vehicle flew its whole mission and landed.
  EXPECT_TRUE(summary["mission_complete"].get<bool>()) << out;
  EXPECT_FALSE(summary["crashed"].get<bool>());
  EXPECT_LT(summary["final_position_m"][2].get<double>(), 0.05);
  EXPECT_GT(summary["truth_samples"].get<size_t>(), 2500u);
  // And the result says what became of the recording.
  EXPECT_FALSE(summary["ok"].get<bool>());
  const auto failure = summary["failure"].get<std::string>();
  EXPECT_EQ(failure.rfind("recording incomplete: flight-recorder exited with code 5 during the flight", 0), 0u) << failure;
  EXPECT_FALSE(summary["recording"]["complete"].get<bool>());
}

TEST(RecorderFlight, RecoverSalvagesTheChunksAroundACorruptOne) {
  const auto dir = work_dir("corrupt");
  const auto file = dir + "/flight.mcap";
  ASSERT_EQ(fly_recorded(dir, file), 0) << flight::test::slurp(dir + "/sitl.log");
  McapReader whole;
  ASSERT_EQ(whole.open(file), "");
  ASSERT_GE(whole.chunks().size(), 4u);
  // One bit, in the middle of the second chunk's compressed records.
  const auto& hit = whole.chunks()[1];
  std::vector<uint8_t> b;
  {
    std::ifstream f(file, std::ios::binary);
    b.assign(std::istreambuf_iterator<char>(f), {});
  }
  b[hit.offset + hit.length / 2] ^= 0x04;
  {
    std::ofstream f(dir + "/damaged.mcap", std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  const pid_t rcv = flight::test::spawn({kBin + "flight-recorder", "recover", dir + "/damaged.mcap", dir + "/recovered.mcap"},
                                        dir + "/recover.log");
  ASSERT_EQ(wait_exit(rcv, 60), 0) << flight::test::slurp(dir + "/recover.log");
  const auto said = flight::test::slurp(dir + "/recover.log");
  EXPECT_NE(said.find("kept " + std::to_string(whole.chunks().size() - 1) + " complete chunks"), std::string::npos) << said;
  EXPECT_NE(said.find("lost 1 damaged chunk(s) holding " + std::to_string(hit.messages) + " messages"), std::string::npos) << said;
  McapReader r;
  ASSERT_EQ(r.open(dir + "/recovered.mcap"), "");
  // Every message of every other chunk, in order, and nothing else.
  ASSERT_EQ(r.messages().size(), whole.messages().size() - hit.messages);
  size_t at = 0, kept = 0;
  for (size_t c = 0; c < whole.chunks().size(); ++c)
    for (uint64_t i = 0; i < whole.chunks()[c].messages; ++i, ++at) {
      if (c == 1) continue;
      ASSERT_EQ(r.messages()[kept].data, whole.messages()[at].data) << "chunk " << c << " message " << i;
      ++kept;
    }
  EXPECT_EQ(metadata_value(r, "recovered", "lost_messages"), std::to_string(hit.messages));
}

TEST(RecorderFlight, ARecordingThatCannotStartEndsTheRunBeforeTakeOff) {
  // Only a recorder that ends mid-flight lets the flight go on: one that never opened its file
  // would leave a lockstep flight waiting for its reader, and nothing has flown yet.
  const auto dir = work_dir("sitl-unwritable");
  EXPECT_EQ(fly_recorded(dir, "/nonexistent-dir/x.mcap"), 1);
  const auto out = flight::test::slurp(dir + "/sitl.log");
  EXPECT_NE(out.find("result: FAILED: flight-recorder exited with code 5"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot open for writing"), std::string::npos) << out;
}
