// flight-estimator: fuses ImuSample and MocapPose (by their stamps, pose_filter.hpp) into a
// StateEstimate at IMU rate (= loop rate).
//
// Subscriptions: flight/imu_sample (ImuSample), flight/mocap_pose (MocapPose)
// Publications:  flight/state_estimate (StateEstimate)
//
// Real time: published on every IMU sample and on every mocap sample, stamped when published
// (sample_stamp_ns is the time of the state). Lockstep: the estimate for step k is published
// once both the IMU sample and the mocap message of step k are in, so the answer never depends
// on which arrived first, and stamped with the step's simulated time.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <map>
#include <mutex>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "flight/dds/lockstep.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MocapPosePubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "flight/rt/histogram.hpp"
#include "flight/rt/rt_thread.hpp"
#include "pose_filter.hpp"

namespace fm = flight::msg;
using flight::estimator::PoseFilter;

namespace {
std::atomic<bool> g_stop{false};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-estimator: IMU + motion-capture state estimate"};
  bool lockstep = false;
  double mocap_timeout_s = 0.25, mocap_rate = 100.0, gravity = 9.81, valid_without_mocap_s = 0.0;
  int domain = 0;
  app.add_flag("--lockstep", lockstep, "wait for each step's IMU sample and mocap message");
  app.add_option("--mocap-timeout", mocap_timeout_s, "estimate is invalid when the newest mocap sample is older, s");
  // flightd's mocap-lost failsafe holds position on the IMU-propagated estimate for a bounded
  // time; that needs the estimate to stay valid beyond the mocap timeout (ESTIMATE_MOCAP_FRESH
  // still says whether mocap is there).
  app.add_option("--valid-without-mocap", valid_without_mocap_s,
                 "the estimate stays valid on the IMU alone this long after the newest mocap sample, s (default: --mocap-timeout)");
  app.add_option("--mocap-rate", mocap_rate, "nominal mocap rate, Hz (sets the per-sample gains)");
  app.add_option("--gravity", gravity, "m/s^2");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  // For comparison only (seed 001's networked study): fuse each pose as if it were seen when it
  // arrived, which is what a filter without the history does.
  bool no_delay_compensation = false;
  app.add_flag("--no-delay-compensation", no_delay_compensation, "fuse poses at their arrival time, not when they were seen");
  int rt_priority = 0;
  app.add_option("--rt-priority", rt_priority,
                 "real time: SCHED_FIFO priority of the DDS threads that deliver samples here, with memory locked, so "
                 "that the sensor path keeps its latency under load (0: SCHED_OTHER)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-estimator [%l] %v");
  if (!(mocap_rate > 0.0) || !(mocap_timeout_s > 0.0)) {
    spdlog::error("--mocap-rate and --mocap-timeout must be positive");
    return 2;
  }
  if (!(valid_without_mocap_s >= 0.0 && valid_without_mocap_s <= 60.0)) {
    spdlog::error("--valid-without-mocap must be in [0, 60] s");
    return 2;
  }
  const double valid_s = std::max(mocap_timeout_s, valid_without_mocap_s);

  flight::estimator::FilterGains gains;
  gains.gravity = gravity;
  gains.mocap_period_s = 1.0 / mocap_rate;
  PoseFilter filter(gains);
  std::mutex filter_m;  // IMU and mocap callbacks may run on different DDS threads

  std::string err;
  flight::dds::stop_on_signals(g_stop);
  // Before the participant: the threads Fast DDS starts inherit the policy.
  if (rt_priority > 0 && !lockstep) flight::dds::run_process_in_real_time({rt_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-estimator", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  if (rt_priority > 0 && !lockstep)
    participant->deliver_in_real_time({rt_priority, [](bool ok, const std::string& m) { ok ? spdlog::info("{}", m) : spdlog::warn("{}", m); }});
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  auto writer = participant->writer<fm::StateEstimate, fm::StateEstimatePubSubType>(topic::state_estimate, stream, err);
  if (!writer) {
    spdlog::error("{}", err);
    return 4;
  }
  uint32_t seq = 0;
  uint64_t next_step = 0;  // lockstep: the step whose IMU and mocap messages we wait for
  fm::StateEstimate last_published;
  bool published_any = false;
  uint64_t resent = 0;
  auto publish = [&](uint64_t stamp, uint64_t step) {
    const auto& s = filter.state();
    fm::StateEstimate e;
    e.stamp_ns(stamp);
    e.sample_stamp_ns(static_cast<uint64_t>(s.stamp_ns));
    e.mocap_sample_stamp_ns(static_cast<uint64_t>(filter.stats().last_mocap_sample_ns));
    e.seq(seq++);
    e.step(step);
    const double mocap_age_s = static_cast<double>(static_cast<int64_t>(stamp) - filter.stats().last_mocap_sample_ns) * 1e-9;
    const bool fresh = filter.initialised() && mocap_age_s <= mocap_timeout_s;
    const bool valid = filter.initialised() && mocap_age_s <= valid_s;
    e.flags((valid ? fm::ESTIMATE_VALID : 0u) | (fresh ? fm::ESTIMATE_MOCAP_FRESH : 0u));
    for (int i = 0; i < 3; ++i) {
      e.position_m()[i] = s.p[i];
      e.velocity_mps()[i] = s.v[i];
      e.angular_velocity_radps()[i] = filter.angular_velocity()[i];
    }
    e.attitude_q({s.q.w(), s.q.x(), s.q.y(), s.q.z()});
    writer->write(e);
    last_published = e;
    published_any = true;
  };
  // Lockstep: the simulator sends a step again when its command did not come (a sample lost
  // around discovery). Our part of that step is done; send its estimate again, unchanged.
  auto resend_if_repeat = [&](uint64_t step) {
    if (published_any && next_step > 0 && step == next_step - 1) {
      writer->write(last_published);
      if (resent++ == 0) spdlog::warn("lockstep: step {} came again; its estimate is re-sent", step);
    }
  };
  auto apply_imu = [&](const fm::ImuSample& m) {
    filter.imu(static_cast<int64_t>(m.sample_stamp_ns()),
               Eigen::Vector3d(m.gyro_radps()[0], m.gyro_radps()[1], m.gyro_radps()[2]),
               Eigen::Vector3d(m.accel_mps2()[0], m.accel_mps2()[1], m.accel_mps2()[2]));
  };
  auto apply_mocap = [&](const fm::MocapPose& m) {
    if (!m.valid()) return;
    const Eigen::Quaterniond q(m.attitude_q()[0], m.attitude_q()[1], m.attitude_q()[2], m.attitude_q()[3]);
    filter.mocap(static_cast<int64_t>(no_delay_compensation ? m.stamp_ns() : m.sample_stamp_ns()),
                 Eigen::Vector3d(m.position_m()[0], m.position_m()[1], m.position_m()[2]), q);
  };

  // Real time: how old each mocap sample is when it gets here (from its capture, the simulator
  // step's time): the sensor path's first two hops and flight-mocap's work, told at exit.
  flight::rt::LatencyHistogram mocap_age;
  // Lockstep: a step is complete when both of its messages are in; whichever comes second runs it.
  struct StepParts {
    bool have_imu = false, have_mocap = false;
    fm::ImuSample imu;
    fm::MocapPose mocap;
  };
  std::map<uint64_t, StepParts> pending;
  auto try_complete = [&] {
    while (true) {
      auto it = pending.find(next_step);
      if (it == pending.end() || !it->second.have_imu || !it->second.have_mocap) return;
      apply_imu(it->second.imu);
      apply_mocap(it->second.mocap);
      publish(it->second.imu.stamp_ns(), next_step);
      pending.erase(it);
      ++next_step;
    }
  };

  auto imu_r = participant->reader<fm::ImuSample, fm::ImuSamplePubSubType>(
      topic::imu_sample, stream,
      [&](const fm::ImuSample& m) {
        std::lock_guard<std::mutex> l(filter_m);
        if (lockstep) {
          if (m.step() < next_step) return resend_if_repeat(m.step());
          auto& p = pending[m.step()];
          p.imu = m;
          p.have_imu = true;
          try_complete();
        } else {
          apply_imu(m);
          publish(static_cast<uint64_t>(flight::rt::monotonic_ns()), m.step());
        }
      },
      err);
  auto mocap_r = participant->reader<fm::MocapPose, fm::MocapPosePubSubType>(
      topic::mocap_pose, stream,
      [&](const fm::MocapPose& m) {
        std::lock_guard<std::mutex> l(filter_m);
        if (lockstep) {
          if (m.step() < next_step) return;
          auto& p = pending[m.step()];
          p.mocap = m;
          p.have_mocap = true;
          try_complete();
        } else if (m.valid()) {
          mocap_age.record(flight::rt::monotonic_ns() - static_cast<int64_t>(m.sample_stamp_ns()));
          // Publish on new information too: waiting for the next IMU sample would add up to one
          // IMU period to every mocap sample's way to the controller.
          apply_mocap(m);
          publish(static_cast<uint64_t>(flight::rt::monotonic_ns()), m.step());
        }
      },
      err);
  if (!imu_r || !mocap_r) {
    spdlog::error("{}", err);
    return 4;
  }
  spdlog::info("{} mode, mocap timeout {} s", lockstep ? "lockstep" : "real-time", mocap_timeout_s);
  // A dead or unmatched motion-capture source must be visible in the log, not only as estimates
  // flightd refuses: say when poses stop (or never start) and when they come back.
  const int64_t started_ns = flight::rt::monotonic_ns();
  bool mocap_missing = false;
  // Lockstep: a step that waits long for one of its two messages says which one, and whether
  // its writer is matched at all, so that a stalled start names the link that did not form.
  uint64_t watched_step = 0;
  int64_t watched_since_ns = flight::rt::monotonic_ns();
  uint64_t reported_step = UINT64_MAX;
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (lockstep) {
      std::lock_guard<std::mutex> l(filter_m);
      const int64_t now = flight::rt::monotonic_ns();
      if (next_step != watched_step) {
        watched_step = next_step;
        watched_since_ns = now;
      }
      const auto it = pending.find(next_step);
      if (it != pending.end() && reported_step != next_step && now - watched_since_ns > 2'000'000'000) {
        reported_step = next_step;
        spdlog::warn("lockstep: step {} has waited {:.1f} s for its {} (IMU writers matched {}, mocap writers matched {})",
                     next_step, static_cast<double>(now - watched_since_ns) * 1e-9,
                     it->second.have_imu ? "motion-capture pose" : "IMU sample", imu_r->matched(), mocap_r->matched());
      }
      continue;
    }
    std::lock_guard<std::mutex> l(filter_m);
    const int64_t last = filter.stats().last_mocap_sample_ns;
    const double age_s = static_cast<double>(flight::rt::monotonic_ns() - (last > 0 ? last : started_ns)) * 1e-9;
    if (!mocap_missing && age_s > std::max(1.0, 2 * mocap_timeout_s)) {
      mocap_missing = true;
      spdlog::warn("no motion-capture pose for {:.1f} s ({} used so far): estimates are marked invalid", age_s,
                   filter.stats().mocap_used);
    } else if (mocap_missing && age_s <= mocap_timeout_s) {
      mocap_missing = false;
      spdlog::info("motion-capture poses are back");
    }
  }
  participant->close(imu_r);
  participant->close(mocap_r);
  std::lock_guard<std::mutex> l(filter_m);
  if (!lockstep) spdlog::info("sensor path: mocap samples reached flight-estimator {}", mocap_age.summary());
  const auto& st = filter.stats();
  spdlog::info("imu {}, mocap used {}, dropped (old {}, out of order {})", st.imu, st.mocap_used, st.mocap_dropped_old,
               st.mocap_dropped_order);
  return 0;
}
