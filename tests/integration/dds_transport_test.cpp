// FLIGHT_DDS_TRANSPORT, the transport choice of the systemd units (deploy/etc/flight.env): a wrong
// value is a clear error, and over UDP a flightd that replaces one that was stopped and killed
// (what the systemd watchdog does to a hung flightd) hears the estimator again. Over Fast DDS
// 2.9's shared-memory transport that replacement heard nothing (docs/systemd.md, "What the guest showed").
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "child_process.hpp"
#include "flight/dds/participant.hpp"
#include "test_domain.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kBin = FLIGHT_BINARY_DIR "/bin/";
const std::string kDeploy = FLIGHT_SOURCE_DIR "/deploy";

bool arms_within(const fs::path& dir, int seconds) {
  for (int i = 0; i < seconds; ++i) {
    const auto r = flight::test::run({kBin + "flightctl", "--timeout", "3", "arm"}, (dir / "arm.txt").string());
    if (r.code == 0) return true;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  return false;
}
}  // namespace

TEST(DdsTransport, AnUnknownTransportIsAClearError) {
  setenv("FLIGHT_DDS_TRANSPORT", "carrier-pigeon", 1);
  std::string err;
  auto p = flight::dds::Participant::create(flight::test::leased_domain(110, 119), "flight-test", err);
  unsetenv("FLIGHT_DDS_TRANSPORT");
  EXPECT_FALSE(p);
  EXPECT_NE(err.find("FLIGHT_DDS_TRANSPORT is 'carrier-pigeon'"), std::string::npos) << err;
}

TEST(DdsTransport, OverUdpAFlightdThatReplacesAStoppedOneHearsTheEstimator) {
  const fs::path dir = fs::temp_directory_path() / ("flight-dds-transport-" + std::to_string(getpid()));
  fs::create_directories(dir);
  setenv("FLIGHT_DDS_TRANSPORT", "udp", 1);
  setenv("FLIGHT_DOMAIN_ID", std::to_string(flight::test::leased_domain(110, 119)).c_str(), 1);
  std::vector<pid_t> stack;
  stack.push_back(flight::test::spawn({kBin + "flight-sim", "--model", kDeploy + "/models/quadrotor.yaml", "--step-rate",
                                       "100", "--physics-rate", "200"},
                                      (dir / "sim.log").string()));
  stack.push_back(flight::test::spawn({kBin + "flight-mocap", "--rate", "100"}, (dir / "mocap.log").string()));
  stack.push_back(flight::test::spawn({kBin + "flight-estimator", "--mocap-rate", "100"}, (dir / "est.log").string()));
  const std::vector<std::string> flightd = {kBin + "flightd", "--config", kDeploy + "/config/flightd.yaml", "--plugin-dir",
                                            FLIGHT_BINARY_DIR "/plugins", "--rate", "100"};
  pid_t first = flight::test::spawn(flightd, (dir / "flightd-1.log").string());
  ASSERT_TRUE(arms_within(dir, 15)) << flight::test::slurp((dir / "arm.txt").string());
  flight::test::run({kBin + "flightctl", "--timeout", "3", "disarm"}, (dir / "disarm.txt").string());
  // What the watchdog sees of a hung flightd, and what it does: SIGABRT, then SIGKILL.
  kill(first, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::seconds(6));
  kill(first, SIGKILL);
  waitpid(first, nullptr, 0);
  const pid_t second = flight::test::spawn(flightd, (dir / "flightd-2.log").string());
  stack.push_back(second);
  EXPECT_TRUE(arms_within(dir, 15)) << flight::test::slurp((dir / "arm.txt").string()) << "\n"
                                    << flight::test::slurp((dir / "flightd-2.log").string());
  flight::test::run({kBin + "flightctl", "--timeout", "3", "disarm"}, (dir / "disarm.txt").string());
  flight::test::stop_all(stack);
  unsetenv("FLIGHT_DDS_TRANSPORT");
  unsetenv("FLIGHT_DOMAIN_ID");
  fs::remove_all(dir);
}
