#include "heli_flight.hpp"

#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight/dds/domain_lease.hpp"
#include "flight/dds/lockstep.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/mission/attitude_steps.hpp"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "follow_report.hpp"
#include "heli_metrics.hpp"
#include "process_group.hpp"

namespace fm = flight::msg;
namespace fs = std::filesystem;

namespace flight::sitl {

namespace {

std::atomic<bool> g_heli_stop{false};

struct TruthAttitude {
  int64_t stamp_ns;
  double pitch, yaw;  // yaw wrapped to (-pi, pi]
};

// flight-sim's helicopter attitude: yaw about world z, then the pitch (nose up) about body y, a
// negative rotation in FLU (services/sim/sim_plant.hpp).
TruthAttitude attitude_of(const fm::PlantTruth& t) {
  const double w = t.attitude_q()[0], x = t.attitude_q()[1], y = t.attitude_q()[2], z = t.attitude_q()[3];
  const double pitch = -std::asin(std::clamp(-2.0 * (x * z - w * y), -1.0, 1.0));
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {static_cast<int64_t>(t.stamp_ns()), pitch, yaw};
}

}  // namespace

int fly_heli(const HeliFlightOptions& o) {
  mission::AttitudeSteps steps;
  if (auto err = mission::AttitudeSteps::load(o.steps_path, steps); !err.empty()) {
    std::cerr << "flight-sitl: " << err << " (a heli2dof model flies a pitch/yaw step file, kind attitude_steps)\n";
    return 2;
  }
  std::string err;
  dds::stop_on_signals(g_heli_stop);
  auto participant = dds::Participant::create(o.domain, "flight-sitl", err);
  if (!participant) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 4;
  }
  using dds::QosKind;
  namespace topic = dds::topic;
  const QosKind stream = o.lockstep ? QosKind::lockstep : QosKind::sensor;
  std::mutex m;
  std::vector<TruthAttitude> truth;
  int64_t mission_t0 = -1;
  fm::ControllerStatus status;
  bool have_status = false;
  int64_t first_truth_wall = 0, last_truth_wall = 0;
  auto wall_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  std::unique_ptr<dds::Reader<fm::PlantTruth>> truth_r;
  std::unique_ptr<dds::Reader<fm::Setpoint>> sp_r;
  std::unique_ptr<dds::Reader<fm::ControllerStatus>> status_r;
  // What this process hears of the flight; made again with the participant when a stalled start
  // moves the flight to another domain.
  auto open_readers = [&]() -> bool {
    truth_r = participant->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(
        topic::plant_truth, stream,
        [&](const fm::PlantTruth& t) {
          std::lock_guard<std::mutex> l(m);
          if (!truth.empty() && static_cast<int64_t>(t.stamp_ns()) <= truth.back().stamp_ns) return;  // a step sent again
          truth.push_back(attitude_of(t));
          last_truth_wall = wall_ns();
          if (!first_truth_wall) first_truth_wall = last_truth_wall;
        },
        err);
    // The step file's time 0 is the cycle flightd started it in: its first Setpoint with a phase.
    sp_r = participant->reader<fm::Setpoint, fm::SetpointPubSubType>(
        topic::setpoint, stream,
        [&](const fm::Setpoint& s) {
          std::lock_guard<std::mutex> l(m);
          if (s.phase() >= 0 && (mission_t0 < 0 || static_cast<int64_t>(s.stamp_ns()) < mission_t0))
            mission_t0 = static_cast<int64_t>(s.stamp_ns());
        },
        err);
    status_r = participant->reader<fm::ControllerStatus, fm::ControllerStatusPubSubType>(
        topic::controller_status, QosKind::command,
        [&](const fm::ControllerStatus& s) {
          std::lock_guard<std::mutex> l(m);
          status = s;
          have_status = true;
        },
        err);
    return truth_r && sp_r && status_r;
  };
  auto close_readers = [&] {
    participant->close(truth_r);
    participant->close(sp_r);
    participant->close(status_r);
  };
  if (!open_readers()) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 4;
  }

  const fs::path bin(o.bin_dir);
  const std::string seed_s = std::to_string(o.seed);
  int domain = o.domain;
  std::unique_ptr<dds::DomainLease> lease;  // of a domain a stalled start moved to
  std::vector<std::pair<std::string, std::vector<std::string>>> procs = {
      {"flight-sim", {(bin / "flight-sim").string(), "--plant", "heli2dof", "--model", o.model, "--disturbance", o.steps_path,
                      "--seed", seed_s, "--step-rate", std::to_string(o.rate), "--physics-rate", std::to_string(4 * o.rate),
                      "--domain", std::to_string(domain)}},
      {"flight-mocap", {(bin / "flight-mocap").string(), "--seed", std::to_string(o.seed + 1000), "--position-noise",
                        std::to_string(o.mocap_noise), "--latency", std::to_string(o.mocap_latency), "--domain", std::to_string(domain)}},
      {"flight-estimator", {(bin / "flight-estimator").string(), "--domain", std::to_string(domain)}},
      {"flightd", {(bin / "flightd").string(), "--config", o.config, "--model", o.model, "--controller", o.controller,
                   "--plugin-dir", o.plugin_dir, "--mission", o.steps_path, "--autostart", "--rate", std::to_string(o.rate),
                   "--domain", std::to_string(domain)}},
  };
  if (!o.params.empty()) procs[3].second.insert(procs[3].second.end(), {"--params", o.params});
  if (!o.trigger.empty()) procs[3].second.insert(procs[3].second.end(), {"--trigger", o.trigger});
  if (o.sensor_priority > 0 && !o.lockstep)
    for (int i = 0; i < 3; ++i) procs[i].second.insert(procs[i].second.end(), {"--rt-priority", std::to_string(o.sensor_priority)});
  if (o.lockstep) {
    for (auto& p : procs) p.second.push_back("--lockstep");
    procs[0].second.insert(procs[0].second.end(), {"--wait-truth-readers", "2"});  // mocap and us
  }
  ProcessGroup group;
  auto start_processes = [&]() -> int {
    for (const auto& [name, args] : procs) {
      if (auto e = group.spawn(name, args, (fs::path(o.run_dir) / (name + ".log")).string()); !e.empty()) {
        std::cerr << "flight-sitl: " << e << "\n";
        return 3;
      }
    }
    return 0;
  };
  if (const int rc = start_processes(); rc != 0) return rc;
  std::printf("flight-sitl: 2-DOF helicopter, step file '%s' (%.0f s) with %s, %s, seed %llu, DDS domain %d, logs in %s\n",
              steps.name().c_str(), steps.duration_s(), o.controller.c_str(), o.lockstep ? "lockstep" : "real time",
              static_cast<unsigned long long>(o.seed), o.domain, o.run_dir.c_str());
  std::fflush(stdout);

  std::string failure;
  bool complete = false, was_armed = false;
  double next_progress_s = 0.0;
  const auto wall_start = std::chrono::steady_clock::now();
  // A start that stalls is made again from nothing, as the multirotor's flights do
  // (flight_sitl_main.cpp): when flight-sim says so, or when no step was simulated 45 s after
  // the start (its 30 s wait for its neighbours and 15 s more) and nobody said why.
  constexpr int kMaxStarts = 3;
  constexpr double kSilentStallS = 45.0;
  int starts = 1;
  auto start_wall = wall_start;
  auto start_again = [&]() -> int {
    end_stalled_start({&group}, starts, [&] { return truth_r->matched() + sp_r->matched() + status_r->matched(); }, g_heli_stop);
    // On a domain of its own: restarted on the same domain, the new start's streams reached
    // this process incompletely (200 truth samples and every event missing from one).
    if (o.own_domain && !move_to_fresh_domain(participant, "flight-sitl", lease, domain, procs, close_readers, open_readers, err)) {
      std::cerr << "flight-sitl: " << err << "\n";
      return 4;
    }
    std::printf("flight-sitl: start %d of %d, on DDS domain %d\n", starts + 1, kMaxStarts, domain);
    std::fflush(stdout);
    {
      std::lock_guard<std::mutex> l(m);
      truth.clear();
      mission_t0 = -1;
      have_status = false;
      first_truth_wall = last_truth_wall = 0;
    }
    ++starts;
    start_wall = std::chrono::steady_clock::now();
    return start_processes();
  };
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (g_heli_stop.load()) {
      failure = "interrupted";
      break;
    }
    if (const Child* c = group.poll()) {
      if (o.lockstep && c->name == "flight-sim" && WIFEXITED(c->status) && WEXITSTATUS(c->status) == dds::kExitStartStalled &&
          starts < kMaxStarts) {
        std::printf("flight-sitl: the flight did not get going (start %d of %d); starting every process again:\n%s", starts,
                    kMaxStarts, failure_report(group, *c, 3).c_str());
        std::fflush(stdout);
        if (const int rc = start_again(); rc != 0) return rc;
        continue;
      }
      failure = failure_report(group, *c);
      break;
    }
    bool stepped = false;
    {
      std::lock_guard<std::mutex> l(m);
      stepped = !truth.empty();
    }
    if (!stepped && starts < kMaxStarts &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count() > kSilentStallS) {
      std::printf("flight-sitl: no step simulated %.0f s after start %d of %d, and nobody said why; starting every process "
                  "again:\n%s",
                  kSilentStallS, starts, kMaxStarts, running_report(group).c_str());
      std::fflush(stdout);
      if (const int rc = start_again(); rc != 0) return rc;
      continue;
    }
    double sim_t = 0.0, pitch = 0.0, yaw = 0.0;
    {
      std::lock_guard<std::mutex> l(m);
      if (!truth.empty()) {
        sim_t = static_cast<double>(truth.back().stamp_ns - truth.front().stamp_ns) * 1e-9;
        pitch = truth.back().pitch;
        yaw = truth.back().yaw;
      }
      if (have_status && status.mission_complete()) {
        complete = true;
        break;
      }
      if (have_status && status.armed()) was_armed = true;
      if (have_status && was_armed && !status.armed()) {
        failure = "disarmed before the step file was complete: " + std::string(status.last_event().data());
        break;
      }
    }
    if (!o.quiet && sim_t >= next_progress_s) {
      std::printf("  t = %5.1f s  pitch %7.3f rad  yaw %7.3f rad\n", sim_t, pitch, yaw);
      std::fflush(stdout);
      next_progress_s += 2.0;
    }
    if (sim_t > steps.duration_s() + 30.0) {
      failure = "the step file did not complete within its duration + 30 s of simulated time";
      break;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() > o.timeout_s) {
      failure = "wall-clock timeout; the processes still running:\n" + running_report(group);
      break;
    }
  }
  const auto killed = group.stop();
  participant->close(truth_r);
  participant->close(sp_r);
  participant->close(status_r);
  for (const auto& k : killed) std::fprintf(stderr, "flight-sitl: %s did not stop on SIGTERM and was killed\n", k.c_str());

  // Truth from the step file's start to its end, against the file's reference; yaw unwrapped.
  std::vector<AttitudeSample> samples;
  double yaw_prev = 0.0, yaw_unwrapped = 0.0;
  bool first = true;
  for (const auto& t : truth) {
    yaw_unwrapped = first ? t.yaw : yaw_unwrapped + std::remainder(t.yaw - yaw_prev, 2.0 * M_PI);
    yaw_prev = t.yaw;
    first = false;
    if (mission_t0 < 0 || t.stamp_ns < mission_t0) continue;
    const double ts = static_cast<double>(t.stamp_ns - mission_t0) * 1e-9;
    if (ts > steps.duration_s() + 1e-9) break;
    const auto ref = steps.at(ts);
    samples.push_back({ts, t.pitch, yaw_unwrapped, ref.pitch_rad, ref.yaw_rad});
  }
  const double dt = 1.0 / o.rate;
  const auto step_m = attitude_step_metrics(samples, steps, dt);
  const auto pulse_m = pulse_metrics(samples, steps);

  const double sim_s = truth.size() > 1 ? static_cast<double>(truth.back().stamp_ns - truth.front().stamp_ns) * 1e-9 : 0.0;
  const double wall_s = static_cast<double>(last_truth_wall - first_truth_wall) * 1e-9;
  const double ratio = wall_s > 0 ? sim_s / wall_s : 0.0;
  std::printf("\n%-12s %-6s %10s %10s %9s %13s %12s %16s\n", "step", "axis", "size (rad)", "overshoot", "rise (s)",
              "settling (s)", "IAE (rad s)", "coupling (mrad)");
  nlohmann::json j_steps = nlohmann::json::array();
  nlohmann::json summary = nlohmann::json::object();
  nlohmann::json coupling = nlohmann::json::object();
  for (const auto& s : step_m) {
    std::printf("%-12s %-6s %10.3f %9.1f%% %9.3f %13.3f %12.4f", s.name.c_str(), s.axis.c_str(), s.size_rad, s.overshoot_pct,
                s.rise_s, s.settling_s, s.iae);
    if (s.coupling_rad >= 0) std::printf(" %9.2f (%s)", s.coupling_rad * 1e3, s.axis == "pitch" ? "yaw" : "pitch");
    std::printf("%s\n", s.settled ? "" : "  (not settled)");
    j_steps.push_back(to_json(s));
    // pitch.overshoot_pct, yaw.settling_s ...: the first step of each axis, for scripts.
    if (!summary.contains(s.axis)) summary[s.axis] = to_json(s);
    if (s.coupling_rad >= 0) {
      const std::string key = s.axis == "pitch" ? "pitch_step_into_yaw_rad" : "yaw_step_into_pitch_rad";
      if (!coupling.contains(key)) coupling[key] = s.coupling_rad;
    }
  }
  nlohmann::json j_pulses = nlohmann::json::array();
  for (const auto& p : pulse_m) {
    std::printf("pulse on %s at %.1f s (%.2f N m): moved it by %.2f mrad, back within 2 %% after %.2f s\n", p.axis.c_str(),
                p.t_s, p.amplitude_nm, p.peak_rad * 1e3, p.recovery_s);
    j_pulses.push_back(to_json(p));
  }
  std::printf("\n%.1f s simulated in %.1f s wall: %.2fx real time\n", sim_s, wall_s, ratio);
  nlohmann::json loop = nlohmann::json::object();
  if (have_status) {
    std::printf("flightd: %llu cycles, %llu overruns, %llu trigger timeouts, %llu estimates rejected, %llu plugin errors\n",
                static_cast<unsigned long long>(status.cycles()), static_cast<unsigned long long>(status.overruns()),
                static_cast<unsigned long long>(status.trigger_timeouts()),
                static_cast<unsigned long long>(status.estimate_rejected()), static_cast<unsigned long long>(status.plugin_errors()));
    loop = {{"cycles", status.cycles()}, {"overruns", status.overruns()}, {"trigger_timeouts", status.trigger_timeouts()},
            {"estimate_rejected", status.estimate_rejected()}, {"plugin_errors", status.plugin_errors()}};
  }
  const nlohmann::json events = read_flightd_events((fs::path(o.run_dir) / "flightd.log").string(), std::max<int64_t>(0, mission_t0));
  if (!events.empty()) {
    std::printf("\nflightd events:\n");
    for (const auto& e : events) std::printf("  %8.2f s  %s\n", e["t_s"].get<double>(), e["text"].get<std::string>().c_str());
  }
  const bool ok = failure.empty() && complete && !step_m.empty();
  if (ok) std::printf("result: ok (step file complete)\n");
  else std::printf("result: FAILED: %s\n", !failure.empty() ? failure.c_str() : complete ? "no step in the record" : "step file not complete");

  summary["ok"] = ok;
  summary["failure"] = failure;
  summary["vehicle"] = "heli2dof";
  summary["mission"] = steps.name();
  summary["controller"] = o.controller;
  summary["lockstep"] = o.lockstep;
  summary["seed"] = o.seed;
  summary["mission_complete"] = complete;
  summary["sim_s"] = sim_s;
  summary["wall_s"] = wall_s;
  summary["realtime_factor"] = ratio;
  summary["truth_samples"] = samples.size();
  summary["flightd"] = loop;
  summary["events"] = events;
  summary["steps"] = j_steps;
  summary["pulses"] = j_pulses;
  summary["coupling"] = coupling;
  if (!o.json_path.empty()) {
    std::ofstream f(o.json_path);
    f << summary.dump(2) << "\n";
    if (!f) std::fprintf(stderr, "flight-sitl: cannot write %s\n", o.json_path.c_str());
  }
  const std::string title = "flight-sitl: 2-DOF helicopter, " + steps.name() + " with " + o.controller +
                            (o.lockstep ? " (lockstep)" : " (real time)");
  if (auto e = write_attitude_plot(o.plot_path, samples, step_m, title); !e.empty()) std::fprintf(stderr, "flight-sitl: %s\n", e.c_str());
  else std::printf("plot: %s\n", o.plot_path.c_str());
  return ok ? 0 : 1;
}

}  // namespace flight::sitl
