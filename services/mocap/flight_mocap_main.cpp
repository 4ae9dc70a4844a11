// flight-mocap: motion capture from the simulator's truth. Samples the pose at the camera rate,
// adds Gaussian noise and delivers each sample after a fixed latency, stamped with both the time
// it was seen (sample_stamp_ns) and the time it is delivered (stamp_ns).
//
// Subscriptions: flight/plant_truth (PlantTruth)
// Publications:  flight/mocap_pose (MocapPose)
//
// --link FILE puts a link model between camera and estimator (lib/link: delay, loss, bursts,
// reordering, range from a ground station), as over seed 001's network or seed 004's radio.
//
// Lockstep: one MocapPose per simulator step, `valid` false when no sample is delivered at that
// step, so that the estimator can tell "no sample yet" from "not arrived yet".
#include <atomic>
#include <csignal>
#include <algorithm>
#include <deque>
#include <random>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <spdlog/spdlog.h>

#include "flight/dds/lockstep.hpp"
#include "flight/link/link_model.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/msg/MocapPosePubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/rt/histogram.hpp"
#include "flight/rt/rt_thread.hpp"

namespace fm = flight::msg;

namespace {
std::atomic<bool> g_stop{false};

struct Pending {
  uint64_t sample_ns;
  uint64_t deliver_ns;
  std::array<double, 3> p;
  std::array<double, 4> q;
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-mocap: motion capture from simulated truth"};
  bool lockstep = false;
  double rate_hz = 100.0, latency_s = 0.005, pos_noise = 0.001, att_noise = 0.001;
  uint64_t seed = 2;
  int domain = 0;
  app.add_flag("--lockstep", lockstep, "publish one message per simulator step");
  app.add_option("--rate", rate_hz, "camera rate, Hz");
  app.add_option("--latency", latency_s, "fixed delivery latency, s");
  app.add_option("--position-noise", pos_noise, "position noise std, m");
  app.add_option("--attitude-noise", att_noise, "attitude noise std per axis, rad");
  app.add_option("--seed", seed, "random seed of the noise");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  std::string link_path;
  app.add_option("--link", link_path, "link model between camera and estimator (YAML with a 'link:' mapping)");
  int rt_priority = 0;
  app.add_option("--rt-priority", rt_priority,
                 "real time: SCHED_FIFO priority of the DDS threads that deliver samples here, with memory locked, so "
                 "that the sensor path keeps its latency under load (0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-mocap [%l] %v");
  flight::link::LinkConfig link_cfg;
  if (!link_path.empty()) {
    if (auto e = flight::link::load_link_config(link_path, link_cfg); !e.empty()) {
      spdlog::error("{}", e);
      return 2;
    }
  }
  // Its own random stream, so that adding a link does not change the noise of the samples.
  flight::link::LinkModel link(link_cfg, seed * 7919 + 13);
  if (!(rate_hz > 0.0) || !(latency_s >= 0.0) || !(pos_noise >= 0.0) || !(att_noise >= 0.0)) {
    spdlog::error("--rate must be positive; --latency and the noise levels must be >= 0");
    return 2;
  }

  std::string err;
  flight::dds::stop_on_signals(g_stop);
  // Before the participant: the threads Fast DDS starts inherit the policy.
  if (rt_priority > 0 && !lockstep) flight::dds::run_process_in_real_time({rt_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-mocap", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  if (rt_priority > 0 && !lockstep)
    participant->deliver_in_real_time({rt_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  using flight::dds::QosKind;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  auto writer = participant->writer<fm::MocapPose, fm::MocapPosePubSubType>(flight::dds::topic::mocap_pose, stream, err);
  if (!writer) {
    spdlog::error("{}", err);
    return 4;
  }

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> pn(0.0, pos_noise), an(0.0, att_noise);
  const auto period_ns = static_cast<uint64_t>(1e9 / rate_hz);
  const auto latency_ns = static_cast<uint64_t>(latency_s * 1e9);
  uint64_t next_sample_ns = 0;
  std::deque<Pending> in_flight;
  uint32_t seq = 0;

  // Lockstep: what we sent for the newest step, for when the simulator sends that step again
  // (its command did not come back: a sample lost around discovery).
  std::vector<fm::MocapPose> sent_for_step;
  uint64_t newest_step = 0;
  bool have_step = false;
  uint64_t resent = 0;

  // Real time: how old each truth sample is when it gets here (its stamp is the simulator step's
  // scheduled time): the first hop of the sensor path, told at exit.
  flight::rt::LatencyHistogram truth_age;
  // Runs on the DDS listener thread: one truth sample in, zero or one pose out.
  auto on_truth = [&](const fm::PlantTruth& t) {
    if (!lockstep) truth_age.record(flight::rt::monotonic_ns() - static_cast<int64_t>(t.stamp_ns()));
    if (lockstep && have_step && t.step() <= newest_step) {
      if (t.step() == newest_step) {
        for (const auto& m : sent_for_step) writer->write(m);
        if (resent++ == 0) spdlog::warn("lockstep: step {} came again; its poses are re-sent", t.step());
      }
      return;
    }
    newest_step = t.step();
    have_step = true;
    sent_for_step.clear();
    const uint64_t now = t.stamp_ns();
    if (now >= next_sample_ns) {
      next_sample_ns = (next_sample_ns == 0 ? now : next_sample_ns) + period_ns;
      if (next_sample_ns <= now) next_sample_ns = now + period_ns;
      Pending p{now, now + latency_ns, {}, {}};
      for (int i = 0; i < 3; ++i) p.p[i] = t.position_m()[i] + pn(rng);
      const Eigen::Quaterniond q(t.attitude_q()[0], t.attitude_q()[1], t.attitude_q()[2], t.attitude_q()[3]);
      const Eigen::Vector3d e(an(rng), an(rng), an(rng));
      const Eigen::Quaterniond noisy = (q * Eigen::Quaterniond(Eigen::AngleAxisd(e.norm(), e.norm() > 0 ? e.normalized() : Eigen::Vector3d::UnitZ()))).normalized();
      p.q = {noisy.w(), noisy.x(), noisy.y(), noisy.z()};
      const auto at = link.transmit(now + latency_ns, {t.position_m()[0], t.position_m()[1], t.position_m()[2]});
      if (at) {
        p.deliver_ns = *at;
        // Delivered in arrival order: with random delays a later sample can overtake.
        const auto pos = std::upper_bound(in_flight.begin(), in_flight.end(), p.deliver_ns,
                                          [](uint64_t d, const Pending& x) { return d < x.deliver_ns; });
        in_flight.insert(pos, p);
      }
    }
    bool sent = false;
    while (!in_flight.empty() && in_flight.front().deliver_ns <= now) {
      const Pending& p = in_flight.front();
      fm::MocapPose m;
      m.stamp_ns(now);
      m.sample_stamp_ns(p.sample_ns);
      m.seq(seq++);
      m.step(t.step());
      m.valid(true);
      m.position_m(p.p);
      m.attitude_q(p.q);
      writer->write(m);
      if (lockstep) sent_for_step.push_back(m);
      in_flight.pop_front();
      sent = true;
    }
    if (lockstep && !sent) {
      fm::MocapPose tick;
      tick.stamp_ns(now);
      tick.step(t.step());
      tick.valid(false);
      writer->write(tick);
      sent_for_step.push_back(tick);
    }
  };
  auto reader = participant->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, stream,
                                                                              on_truth, err);
  if (!reader) {
    spdlog::error("{}", err);
    return 4;
  }
  spdlog::info("{} Hz, latency {} ms, noise {} mm / {} mrad", rate_hz, latency_s * 1e3, pos_noise * 1e3, att_noise * 1e3);
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  participant->close(reader);
  if (!lockstep) spdlog::info("sensor path: truth reached flight-mocap {}", truth_age.summary());
  if (!link_path.empty()) {
    const auto& ls = link.stats();
    spdlog::info("link: {} samples, {} delivered, lost {} (random {}, burst {}, out of range {}, outage {}), {} reordered",
                 ls.sent, ls.delivered, ls.lost(), ls.lost_random, ls.lost_burst, ls.lost_range, ls.lost_outage, ls.reordered);
  }
  return 0;
}
