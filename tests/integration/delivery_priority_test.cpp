// Participant::set_delivery_priority: the Fast DDS thread that delivers a reader's samples makes
// itself SCHED_FIFO the first time it does, says so once, and a participant without it leaves
// its threads alone. The samples come from another process (flight-sim in real time), because
// Fast DDS delivers within one process on the writer's own thread.
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "child_process.hpp"
#include "flight/dds/domain_lease.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/PlantTruthPubSubTypes.h"

namespace fs = std::filesystem;
namespace fm = flight::msg;

namespace {
struct Seen {
  std::mutex m;
  std::set<pid_t> threads;
  int samples = 0;
  int fifo_samples = 0;  // delivered on a SCHED_FIFO thread at the asked priority
  int other_samples = 0;  // delivered on a SCHED_OTHER thread
};

void note(Seen& s, int want_priority) {
  int policy = 0;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &policy, &p);
  std::lock_guard<std::mutex> l(s.m);
  s.threads.insert(gettid());
  ++s.samples;
  if (policy == SCHED_FIFO && p.sched_priority == want_priority) ++s.fifo_samples;
  if (policy == SCHED_OTHER) ++s.other_samples;
}
}  // namespace

TEST(DeliveryPriority, TheDeliveringThreadBecomesFifoOnceAndOnlyWhereAsked) {
  flight::dds::DomainLease lease(10, 39);
  ASSERT_GE(lease.domain(), 0);
  const fs::path dir = fs::temp_directory_path() / ("flight-delivery-priority-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const pid_t sim = flight::test::spawn({FLIGHT_BINARY_DIR "/bin/flight-sim", "--model", FLIGHT_SOURCE_DIR "/deploy/models/quadrotor.yaml",
                                         "--step-rate", "200", "--physics-rate", "400", "--domain", std::to_string(lease.domain())},
                                        (dir / "sim.log").string());
  ASSERT_GT(sim, 0);

  std::string err;
  auto rt = flight::dds::Participant::create(lease.domain(), "flight-test-rt", err);
  auto plain = flight::dds::Participant::create(lease.domain(), "flight-test-plain", err);
  ASSERT_TRUE(rt && plain) << err;
  std::mutex reports_m;
  std::vector<std::pair<bool, std::string>> reports;
  rt->set_delivery_priority({57, [&](bool ok, const std::string& m) {
                               std::lock_guard<std::mutex> l(reports_m);
                               reports.emplace_back(ok, m);
                             }});
  Seen on_rt, on_plain;
  auto r1 = rt->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, flight::dds::QosKind::sensor,
                                                                [&](const fm::PlantTruth&) { note(on_rt, 57); }, err);
  auto r2 = plain->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
      flight::dds::topic::plant_truth, flight::dds::QosKind::sensor, [&](const fm::PlantTruth&) { note(on_plain, 57); }, err);
  ASSERT_TRUE(r1 && r2) << err;
  const bool enough = flight::dds::wait_until(
      [&] {
        std::lock_guard<std::mutex> a(on_rt.m), b(on_plain.m);
        return on_rt.samples >= 200 && on_plain.samples >= 200;
      },
      std::chrono::seconds(20));
  rt->close(r1);
  plain->close(r2);
  flight::test::stop_all({sim});
  ASSERT_TRUE(enough) << "samples: " << on_rt.samples << " / " << on_plain.samples << "\n"
                      << flight::test::slurp((dir / "sim.log").string());

  // Only the first sample on each thread may come before its promotion.
  std::lock_guard<std::mutex> l(reports_m);
  ASSERT_EQ(reports.size(), on_rt.threads.size()) << "one report per delivering thread";
  if (geteuid() == 0) {
    for (const auto& [ok, m] : reports) {
      EXPECT_TRUE(ok) << m;
      EXPECT_NE(m.find("SCHED_FIFO priority 57"), std::string::npos) << m;
    }
    EXPECT_GE(on_rt.fifo_samples, on_rt.samples - static_cast<int>(on_rt.threads.size()));
  } else {
    // Without CAP_SYS_NICE the process is told, and keeps running SCHED_OTHER.
    for (const auto& [ok, m] : reports) {
      EXPECT_FALSE(ok);
      EXPECT_NE(m.find("refused"), std::string::npos) << m;
    }
    EXPECT_EQ(on_rt.other_samples, on_rt.samples);
  }
  // The participant that did not ask keeps Fast DDS's scheduling, and so does this thread.
  EXPECT_EQ(on_plain.other_samples, on_plain.samples);
  EXPECT_EQ(on_plain.fifo_samples, 0);
  int policy = -1;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &policy, &p);
  EXPECT_EQ(policy, SCHED_OTHER);
  fs::remove_all(dir);
}
