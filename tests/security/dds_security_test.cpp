// DDS-Security as deployed by deploy/security/make-keys.sh: strangers cannot drive the motors or
// read what the vehicle says, an authenticated process cannot publish what its permissions do not
// grant, missing keys are a clear error, and a secured lockstep flight flies as before.
//
// Each check has its positive control beside it (the permitted identity does get through), so
// that a broken set-up cannot pass as "nothing arrived".
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "test_domain.hpp"

namespace fs = std::filesystem;
namespace fm = flight::msg;
using flight::dds::Participant;
using flight::dds::QosKind;

namespace {
const std::string kBin = FLIGHT_BINARY_DIR "/bin/";
const std::string kModel = FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml";

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return f ? nlohmann::json::parse(f, nullptr, false) : nlohmann::json();
}

// Sets (or, with nullptr, clears) an environment variable for the life of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_) setenv(name_, old_.c_str(), 1);
    else unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

class DdsSecurity : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("flight-dds-security-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The simulation profile (flight-sim may read commands, for the flight below) and one extra
    // identity with a valid certificate that may only read the controller's status.
    const auto r = flight::test::run({"bash", FLIGHT_SOURCE_DIR "/deploy/security/make-keys.sh", (dir_ / "keys").string(),
                                      "--profile", "simulation", "--extra", "intruder:-:flight/controller_status"},
                                     (dir_ / "make-keys.txt").string());
    ASSERT_EQ(r.code, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string keys() { return (dir_ / "keys").string(); }
  static int domain() { return flight::test::leased_domain(120, 144); }

  // flight-motors, secured, on a loopback bus for `seconds` while `publish` runs; its counters.
  nlohmann::json motors_while(const std::function<void()>& publish) {
    const fs::path stats = dir_ / "motors.json";
    fs::remove(stats);
    pid_t pid;
    {
      ScopedEnv sec("FLIGHT_DDS_SECURITY", keys().c_str());
      ScopedEnv id("FLIGHT_DDS_IDENTITY", nullptr);
      ScopedEnv dom("FLIGHT_DOMAIN_ID", std::to_string(domain()).c_str());
      pid = flight::test::spawn({kBin + "flight-motors", "--interface", "udp:" + std::to_string(30000 + getpid() % 20000),
                                 "--model", kModel, "--stats-json", stats.string()},
                                (dir_ / "motors.txt").string());
    }
    EXPECT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::seconds(2));  // its participant authenticated and matched
    publish();
    kill(pid, SIGTERM);
    int st = 0;
    waitpid(pid, &st, 0);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << flight::test::slurp((dir_ / "motors.txt").string());
    return read_json(stats);
  }

  // Armed commands at 200 Hz for 2 s from a participant created with these settings. Returns how
  // many readers the writer matched at most (a stranger's writer should match none).
  static int drive(const char* security_dir, const char* identity) {
    ScopedEnv sec("FLIGHT_DDS_SECURITY", security_dir);
    ScopedEnv id("FLIGHT_DDS_IDENTITY", identity);
    std::string err;
    auto p = Participant::create(domain(), "flight-test-driver", err);
    if (!p) {
      ADD_FAILURE() << err;
      return -1;
    }
    auto w = p->writer<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(flight::dds::topic::actuator_command,
                                                                           QosKind::command, err);
    if (!w) {
      ADD_FAILURE() << err;
      return -1;
    }
    // A permitted writer gets a few seconds to authenticate and match (slower on a loaded
    // machine), so that the count below is about permission, not about start-up; a stranger's
    // never matches, and it sends all the same.
    flight::dds::wait_until([&] { return w->matched() > 0; }, std::chrono::seconds(identity ? 15 : 3));
    int matched = 0;
    fm::ActuatorCommand c;
    c.armed(true);
    c.count(4);
    for (int i = 0; i < 4; ++i) c.rotor_speed_radps()[i] = 600.0;
    for (int k = 0; k < 400; ++k) {
      c.seq(static_cast<uint32_t>(k));
      c.stamp_ns(static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
      w->write(c);
      matched = std::max(matched, w->matched());
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return matched;
  }

  static fs::path dir_;
};
fs::path DdsSecurity::dir_;

TEST_F(DdsSecurity, AStrangerCannotDriveTheMotorsButFlightdCan) {
  int matched = -1;
  const auto stranger = motors_while([&] { matched = drive(nullptr, nullptr); });
  ASSERT_TRUE(stranger.is_object());
  EXPECT_EQ(matched, 0) << "an unauthenticated writer matched the secured flight-motors";
  // "commands" counts the one stop command flight-motors gives itself when it ends; "raw" ones
  // are those of an armed command, which must never have been sent.
  EXPECT_LE(stranger["commands"].get<int>(), 1) << stranger.dump();
  EXPECT_EQ(stranger["raw_commands_sent"].get<int>(), 0) << stranger.dump();

  // The positive control: the same commands as flightd's identity reach the ESCs.
  const auto own = motors_while([&] { matched = drive(keys().c_str(), "flightd"); });
  ASSERT_TRUE(own.is_object());
  EXPECT_EQ(matched, 1);
  EXPECT_GT(own["raw_commands_sent"].get<int>(), 300) << own.dump();
}

TEST_F(DdsSecurity, AnAuthenticatedProcessCannotPublishWhatItsPermissionsDoNotGrant) {
  for (const char* who : {"intruder", "flight-estimator", "flight-recorder"}) {
    ScopedEnv sec("FLIGHT_DDS_SECURITY", keys().c_str());
    ScopedEnv id("FLIGHT_DDS_IDENTITY", who);
    std::string err;
    auto p = Participant::create(domain(), "flight-test", err);
    ASSERT_TRUE(p) << who << ": " << err;  // a valid certificate joins the domain
    auto w = p->writer<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(flight::dds::topic::actuator_command,
                                                                           QosKind::command, err);
    EXPECT_FALSE(w) << who << " may publish ActuatorCommand";
    EXPECT_NE(err.find("may not publish"), std::string::npos) << err;
  }
  // What the permissions do grant works for the same identities.
  ScopedEnv sec("FLIGHT_DDS_SECURITY", keys().c_str());
  ScopedEnv id("FLIGHT_DDS_IDENTITY", "flight-recorder");
  std::string err;
  auto p = Participant::create(domain(), "flight-test", err);
  ASSERT_TRUE(p) << err;
  auto r = p->reader<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(
      flight::dds::topic::actuator_command, QosKind::command, [](const fm::ActuatorCommand&) {}, err);
  EXPECT_TRUE(r) << err;
  p->close(r);
}

// make-keys.sh --vehicle: the grants are for the vehicle's namespace (FLIGHT_VEHICLE), so
// that flightd of vehicle alpha may command alpha's motors and neither another vehicle's nor
// the un-namespaced ones.
TEST_F(DdsSecurity, AVehiclesKeysGrantItsOwnNamespaceOnly) {
  const fs::path alpha = dir_ / "alpha-keys";
  const auto made = flight::test::run({"bash", FLIGHT_SOURCE_DIR "/deploy/security/make-keys.sh", alpha.string(), "--vehicle", "alpha"},
                                      (dir_ / "make-keys-alpha.txt").string());
  ASSERT_EQ(made.code, 0) << made.out;
  ScopedEnv sec("FLIGHT_DDS_SECURITY", alpha.c_str());
  ScopedEnv id("FLIGHT_DDS_IDENTITY", "flightd");
  ScopedEnv veh("FLIGHT_VEHICLE", "alpha");
  std::string err;
  auto p = Participant::create(domain(), "flightd", err);
  ASSERT_TRUE(p) << err;
  auto own = p->writer<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(flight::dds::topic::actuator_command,
                                                                             QosKind::command, err);
  EXPECT_TRUE(own) << err;
  for (const char* other : {"bravo", ""}) {
    err.clear();
    auto w = p->writer_in<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(other, flight::dds::topic::actuator_command,
                                                                                QosKind::command, err);
    EXPECT_FALSE(w) << "alpha's flightd may publish '" << other << "' actuator_command";
    EXPECT_NE(err.find("may not publish"), std::string::npos) << err;
  }
  if (own) p->close(own);
}

TEST_F(DdsSecurity, AStrangerHearsNothingOfASecuredVehicle) {
  std::atomic<int> heard{0};
  std::string err;
  auto stranger = Participant::create(domain(), "flight-test-eavesdropper", err);
  ASSERT_TRUE(stranger) << err;
  auto r = stranger->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
      flight::dds::topic::plant_truth, QosKind::sensor, [&](const fm::PlantTruth&) { ++heard; }, err);
  ASSERT_TRUE(r) << err;
  std::atomic<int> heard_by_recorder{0};
  ScopedEnv sec("FLIGHT_DDS_SECURITY", keys().c_str());
  ScopedEnv id("FLIGHT_DDS_IDENTITY", "flight-recorder");
  auto recorder = Participant::create(domain(), "flight-test-recorder", err);
  ASSERT_TRUE(recorder) << err;
  auto rr = recorder->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
      flight::dds::topic::plant_truth, QosKind::sensor, [&](const fm::PlantTruth&) { ++heard_by_recorder; }, err);
  ASSERT_TRUE(rr) << err;
  {
    ScopedEnv id_sim("FLIGHT_DDS_IDENTITY", "flight-sim");
    auto sim = Participant::create(domain(), "flight-test-sim", err);
    ASSERT_TRUE(sim) << err;
    auto w = sim->writer<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, QosKind::sensor, err);
    ASSERT_TRUE(w) << err;
    ASSERT_TRUE(flight::dds::wait_until([&] { return w->matched() >= 1; }, std::chrono::seconds(10)));
    fm::PlantTruth t;
    for (int k = 0; k < 300; ++k) {
      t.seq(static_cast<uint32_t>(k));
      w->write(t);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_EQ(w->matched(), 1) << "the writer matched the stranger too";
  }
  EXPECT_GT(heard_by_recorder.load(), 200);
  EXPECT_EQ(heard.load(), 0);
  stranger->close(r);
  recorder->close(rr);
}

TEST_F(DdsSecurity, MissingOrForeignKeysAreAClearErrorNotAnOpenParticipant) {
  {
    ScopedEnv sec("FLIGHT_DDS_SECURITY", (dir_ / "nowhere").c_str());
    std::string err;
    EXPECT_FALSE(Participant::create(domain(), "flightd", err));
    EXPECT_NE(err.find("nowhere/ca.pem is missing"), std::string::npos) << err;
    const auto r = flight::test::run({kBin + "flightd", "--config", FLIGHT_SOURCE_DIR "/deploy/config/flightd.yaml",
                                      "--plugin-dir", FLIGHT_BINARY_DIR "/plugins"},
                                     (dir_ / "flightd.txt").string());
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.out.find("DDS-Security is on"), std::string::npos) << r.out;
  }
  {
    // An identity the CA never signed: a second, foreign set of keys with its own CA.
    const auto r = flight::test::run({"bash", FLIGHT_SOURCE_DIR "/deploy/security/make-keys.sh", (dir_ / "foreign").string()},
                                     (dir_ / "foreign.txt").string());
    ASSERT_EQ(r.code, 0) << r.out;
    fs::create_directories(dir_ / "mixed");
    fs::copy(keys() + "/ca.pem", dir_ / "mixed" / "ca.pem");
    fs::copy(keys() + "/governance.p7s", dir_ / "mixed" / "governance.p7s");
    fs::copy(dir_ / "foreign" / "flightd", dir_ / "mixed" / "flightd", fs::copy_options::recursive);
    ScopedEnv sec("FLIGHT_DDS_SECURITY", (dir_ / "mixed").c_str());
    std::string err;
    EXPECT_FALSE(Participant::create(domain(), "flightd", err)) << "a certificate from another CA was accepted";
    EXPECT_NE(err.find("DDS-Security"), std::string::npos) << err;
  }
}

TEST_F(DdsSecurity, ASecuredLockstepFlightFliesExactlyAsAnOpenOne) {
  // Lockstep is deterministic: with the same seed, security must change nothing of the flight.
  auto fly = [&](const char* security, const std::string& tag) {
    ScopedEnv sec("FLIGHT_DDS_SECURITY", security);
    ScopedEnv id("FLIGHT_DDS_IDENTITY", nullptr);
    const auto r = flight::test::run({kBin + "flight-sitl", "--lockstep", "--quiet", "--seed", "3", "--mission",
                                      FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml", "--run-dir",
                                      (dir_ / ("flight-" + tag)).string(), "--json", (dir_ / (tag + ".json")).string(),
                                      "--timeout", "240"},
                                     (dir_ / ("sitl-" + tag + ".txt")).string());
    EXPECT_EQ(r.code, 0) << r.out;
    return read_json(dir_ / (tag + ".json"));
  };
  const auto secured = fly(keys().c_str(), "secured");
  const auto open = fly(nullptr, "open");
  ASSERT_TRUE(secured.is_object());
  ASSERT_TRUE(open.is_object());
  EXPECT_TRUE(secured["ok"].get<bool>());
  EXPECT_LT(secured["hover"]["rms_m"].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(secured["hover"]["rms_m"].get<double>(), open["hover"]["rms_m"].get<double>());
  EXPECT_DOUBLE_EQ(secured["step"]["max_m"].get<double>(), open["step"]["max_m"].get<double>());
}

}  // namespace
