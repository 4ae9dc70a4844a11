// Discovery through a Fast DDS discovery server (fast-discovery-server, Debian's fastdds-tools),
// for networks that drop multicast and for many vehicles.
//
// DiscoveryServer.ClientsFindEachOtherThroughTheServerOnly: two participants, clients of a server
// port (ROS_DISCOVERY_SERVER, read by Fast DDS at participant creation), match when the server
// runs and do not when nothing listens there: discovery went through the server, not multicast.
// DiscoveryServer.ALockstepFlightThroughTheServerFliesAsOverMulticast: flight-sitl
// --discovery-server flies the same seed to the same figures as a flight without it.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "flight/dds/domain_lease.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "child_process.hpp"

namespace {

namespace fs = std::filesystem;
namespace fm = flight::msg;
using flight::dds::Participant;
using flight::dds::QosKind;
using namespace std::chrono_literals;

const std::string kBin = FLIGHT_BINARY_DIR "/bin/";

// Whether a writer and a reader in two client participants of `server` match within `wait`.
bool pair_matches(int domain, const std::string& server, std::chrono::milliseconds wait) {
  setenv("ROS_DISCOVERY_SERVER", server.c_str(), 1);
  std::string err;
  auto a = Participant::create(domain, "discovery-test-writer", err);
  auto b = Participant::create(domain, "discovery-test-reader", err);
  unsetenv("ROS_DISCOVERY_SERVER");
  EXPECT_TRUE(a && b) << err;
  if (!a || !b) return false;
  auto w = a->writer<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, QosKind::sensor, err);
  auto r = b->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, QosKind::sensor,
                                                                [](const fm::PlantTruth&) {}, err);
  EXPECT_TRUE(w && r) << err;
  const bool matched = w && r && flight::dds::wait_until([&] { return r->matched() >= 1 && w->matched() >= 1; }, wait);
  b->close(r);
  a->close(w);
  return matched;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(flight::test::slurp(p.string()), nullptr, false); }

}  // namespace

TEST(DiscoveryServer, ClientsFindEachOtherThroughTheServerOnly) {
  flight::dds::DomainLease lease(145, 149);
  ASSERT_GE(lease.domain(), 0) << "no free DDS domain in 145..149";
  const int domain = lease.domain();
  const std::string port = std::to_string(21811 + domain);
  const std::string where = "127.0.0.1:" + port;
  const fs::path dir = fs::temp_directory_path() / ("flight-discovery-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  // Nothing listens on the port: clients announce themselves to no one and never match.
  EXPECT_FALSE(pair_matches(domain, where, 4s)) << "clients matched without a server (multicast?)";
  const pid_t server = flight::test::spawn({"/usr/bin/fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", port},
                                           (dir / "server.log").string());
  ASSERT_GT(server, 0);
  ASSERT_TRUE(flight::dds::wait_until(
      [&] { return flight::test::slurp((dir / "server.log").string()).find("Server is running") != std::string::npos; }, 10s))
      << flight::test::slurp((dir / "server.log").string());
  EXPECT_TRUE(pair_matches(domain, where, 15s)) << "clients of a running server did not match";
  kill(server, SIGTERM);
  int st = 0;
  waitpid(server, &st, 0);
  fs::remove_all(dir);
}

TEST(DiscoveryServer, ALockstepFlightThroughTheServerFliesAsOverMulticast) {
  const fs::path dir = fs::temp_directory_path() / ("flight-discovery-flight-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto fly = [&](bool through_server, const std::string& tag) {
    std::vector<std::string> args = {kBin + "flight-sitl", "--lockstep", "--quiet", "--seed", "3", "--mission",
                                     FLIGHT_SOURCE_DIR "/deploy/missions/can_hover.yaml", "--run-dir", (dir / tag).string(),
                                     "--json", (dir / (tag + ".json")).string(), "--timeout", "240"};
    if (through_server) args.push_back("--discovery-server");
    const auto r = flight::test::run(args, (dir / (tag + ".txt")).string());
    EXPECT_EQ(r.code, 0) << r.out;
    if (through_server) EXPECT_NE(r.out.find("discovery through the server at 127.0.0.1:"), std::string::npos) << r.out;
    return read_json(dir / (tag + ".json"));
  };
  const auto served = fly(true, "server");
  const auto open = fly(false, "multicast");
  ASSERT_TRUE(served.is_object());
  ASSERT_TRUE(open.is_object());
  EXPECT_TRUE(served["ok"].get<bool>());
  EXPECT_NE(flight::test::slurp((dir / "server" / "discovery-server.log").string()).find("Server is running"), std::string::npos);
  EXPECT_LT(served["hover"]["rms_m"].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(served["hover"]["rms_m"].get<double>(), open["hover"]["rms_m"].get<double>());
  EXPECT_DOUBLE_EQ(served["step"]["max_m"].get<double>(), open["step"]["max_m"].get<double>());
  fs::remove_all(dir);
}
