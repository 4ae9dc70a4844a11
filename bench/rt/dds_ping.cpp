#include "dds_ping.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "flight/dds/participant.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/rt/rt_thread.hpp"

namespace flight::bench {

namespace {
std::atomic<bool> g_pong_stop{false};
void on_signal(int) { g_pong_stop = true; }
constexpr const char* kPing = "bench/ping";
constexpr const char* kPong = "bench/pong";
}  // namespace

static void report(bool ok, const std::string& m) {
  if (!ok) std::fprintf(stderr, "ping-pong: %s\n", m.c_str());
}

// Stage k of a chain reads bench/ping (k = 0) or bench/ping/k; the last stage stamps the arrival
// and answers on bench/pong, the others pass the sample on unchanged to the next stage.
int run_pong(int domain, int priority, int stage, int hops) {
  const bool last = stage == hops - 1;
  std::string err;
  auto p = dds::Participant::create(domain, last ? "flight-bench-pong" : "flight-bench-relay", err);
  if (!p) {
    std::fprintf(stderr, "pong: %s\n", err.c_str());
    return 4;
  }
  if (priority > 0) p->set_delivery_priority({priority, report});
  auto topic_of = [](int k) { return k == 0 ? std::string(kPing) : std::string(kPing) + "/" + std::to_string(k); };
  auto w = p->writer<msg::ImuSample, msg::ImuSamplePubSubType>(last ? std::string(kPong) : topic_of(stage + 1),
                                                               dds::QosKind::sensor, err);
  auto r = p->reader<msg::ImuSample, msg::ImuSamplePubSubType>(topic_of(stage), dds::QosKind::sensor,
                                                                [&](const msg::ImuSample& s) {
                                                                  msg::ImuSample echo = s;
                                                                  if (last) echo.sample_stamp_ns(static_cast<uint64_t>(rt::monotonic_ns()));
                                                                  w->write(echo);
                                                                },
                                                                err);
  if (!w || !r) {
    std::fprintf(stderr, "pong: %s\n", err.c_str());
    return 4;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  while (!g_pong_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  p->close(r);
  return 0;
}

PingResult run_ping(int domain, double seconds, double rate_hz, int priority) {
  PingResult out;
  std::string err;
  auto p = dds::Participant::create(domain, "flight-bench-ping", err);
  if (!p) {
    std::fprintf(stderr, "ping: %s\n", err.c_str());
    return out;
  }
  if (priority > 0) p->set_delivery_priority({priority, report});
  std::mutex m;
  auto w = p->writer<msg::ImuSample, msg::ImuSamplePubSubType>(kPing, dds::QosKind::sensor, err);
  auto r = p->reader<msg::ImuSample, msg::ImuSamplePubSubType>(
      kPong, dds::QosKind::sensor,
      [&](const msg::ImuSample& s) {
        const auto sent = static_cast<int64_t>(s.stamp_ns());
        const double rtt_us = static_cast<double>(rt::monotonic_ns() - sent) / 1000.0;
        const double one_way_us = static_cast<double>(static_cast<int64_t>(s.sample_stamp_ns()) - sent) / 1000.0;
        std::lock_guard<std::mutex> l(m);
        out.half_rtt_us.push_back(rtt_us / 2.0);
        out.one_way_us.push_back(one_way_us);
      },
      err);
  if (!w || !r) {
    std::fprintf(stderr, "ping: %s\n", err.c_str());
    return out;
  }
  if (!dds::wait_until([&] { return w->matched() > 0 && r->matched() > 0; }, std::chrono::seconds(10))) return out;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // both directions matched
  {
    std::lock_guard<std::mutex> l(m);
    out = PingResult{};
  }
  // The sender is the sensor's clock: at SCHED_FIFO it stamps and writes on time, as flight-sim's
  // step loop does with --rt-priority. Back to SCHED_OTHER afterwards (this is the bench's thread).
  sched_param before{};
  int policy_before = SCHED_OTHER;
  pthread_getschedparam(pthread_self(), &policy_before, &before);
  if (priority > 0) {
    const auto fifo = rt::configure_sched_fifo(priority);
    report(fifo.ok, "ping sender: " + fifo.message);
  }
  const auto period = static_cast<int64_t>(1e9 / rate_hz);
  const int64_t t0 = rt::monotonic_ns();
  msg::ImuSample s;
  for (int64_t next = t0; next - t0 < static_cast<int64_t>(seconds * 1e9); next += period) {
    rt::sleep_until_ns(next);
    s.stamp_ns(static_cast<uint64_t>(rt::monotonic_ns()));
    s.seq(s.seq() + 1);
    w->write(s);
  }
  pthread_setschedparam(pthread_self(), policy_before, &before);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  p->close(r);
  std::lock_guard<std::mutex> l(m);
  return out;
}

}  // namespace flight::bench
