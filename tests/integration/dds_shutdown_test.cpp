// A process that ends right after it wrote must not take its last samples with it: a reliable
// writer deleted with samples a reader has not acknowledged drops them, and the recorder, a little
// behind the simulator when a flight ends, once lost the last 0.14 s of PlantTruth that way.
// ~Participant waits (up to Participant::kDrainLimit) for the acknowledgments first.
//
// DdsShutdown.AWriterThatEndsRightAfterWritingDeliversEverySampleToASlowReader: a forked child
// writes a burst of lockstep (reliable, keep-all) samples and destroys its participant at once;
// the parent reads them slowly, as a busy recorder does, and must receive every one, in order.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "flight/dds/participant.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "test_domain.hpp"

namespace {

namespace fm = flight::msg;
using flight::dds::Participant;
using flight::dds::QosKind;
using namespace std::chrono_literals;

constexpr int kSamples = 2000;

// The child: one writer, a burst, then the end of the process (exit code: 0, or what failed).
int write_burst_and_end(int domain) {
  std::string err;
  auto p = Participant::create(domain, "flight-test-burst", err);
  if (!p) return 2;
  auto w = p->writer<fm::PlantTruth, fm::PlantTruthPubSubType>("test/burst", QosKind::lockstep, err);
  if (!w) return 3;
  if (!flight::dds::wait_until([&] { return w->matched() >= 1; }, 20s)) return 4;
  fm::PlantTruth t;
  for (int i = 0; i < kSamples; ++i) {
    t.step(static_cast<uint64_t>(i));
    if (!w->write(t)) return 5;
  }
  return 0;  // p is destroyed here, as at the end of any process's main
}

TEST(DdsShutdown, AWriterThatEndsRightAfterWritingDeliversEverySampleToASlowReader) {
  const int domain = flight::test::leased_domain(150, 209);
  ASSERT_GE(domain, 0);
  // Fork before this process starts any Fast DDS thread.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) _exit(write_burst_and_end(domain));

  std::mutex m;
  std::vector<uint64_t> steps;
  std::string err;
  auto p = Participant::create(domain, "flight-test-slow-reader", err);
  ASSERT_TRUE(p) << err;
  auto r = p->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
      "test/burst", QosKind::lockstep,
      [&](const fm::PlantTruth& t) {
        std::this_thread::sleep_for(200us);  // 2000 samples: 0.4 s (at least) behind the writer
        std::lock_guard<std::mutex> l(m);
        steps.push_back(t.step());
      },
      err);
  ASSERT_TRUE(r) << err;
  int st = 0;
  ASSERT_EQ(waitpid(child, &st, 0), child);
  ASSERT_TRUE(WIFEXITED(st));
  ASSERT_EQ(WEXITSTATUS(st), 0) << "the writer failed (2 participant, 3 writer, 4 no match, 5 write)";
  // The writer is gone; what it had handed over is still being delivered.
  flight::dds::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return steps.size() >= static_cast<size_t>(kSamples);
      },
      10s);
  p->close(r);
  ASSERT_EQ(steps.size(), static_cast<size_t>(kSamples));
  for (size_t i = 0; i < steps.size(); ++i) ASSERT_EQ(steps[i], i) << "sample " << i;
}

}  // namespace
