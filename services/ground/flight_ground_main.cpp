// flight-ground: a ground station that streams position references to flightd's follow mode,
// over a modelled radio link. The reference comes from a built-in pattern (ground_pattern.hpp)
// or a mission file; each one is sent through a LinkModel (lib/link: delay, loss, bursts,
// reordering, outage, and seed 004's range, from the link's station_m to the vehicle's true
// position) and published when the link delivers it, stamped with the time it was produced.
//
// Subscriptions: flight/plant_truth (PlantTruth: the clock, and the vehicle's position for the range)
// Publications:  flight/ground_setpoint (GroundSetpoint)
//
// Lockstep: one GroundSetpoint per simulator step, `valid` false when the link delivers nothing
// at that step, so that flightd knows the step's delivery is complete (see control_loop.hpp).
//
// Relay (--relay-from MASTER --offset DX DY DZ): a formation's short-range link (seed 004, Fig.
// 1). The reference is where the master is, from its StateEstimate in namespace MASTER (position
// and velocity), plus the offset, sent through the link model into this process's own namespace
// (FLIGHT_VEHICLE: the follower). In lockstep the answer to step k uses the master's estimate
// of step k, waiting for it when the follower's truth comes first, so that the formation flies
// the same way however the processes are scheduled.
//
// Subscriptions (relay): MASTER/flight/state_estimate (StateEstimate)
#include <atomic>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/link/link_model.hpp"
#include "flight/mission/mission.hpp"
#include "flight/msg/GroundSetpointPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "ground_pattern.hpp"

namespace fm = flight::msg;

namespace {
std::atomic<bool> g_stop{false};

struct InFlight {
  uint64_t deliver_ns;
  fm::GroundSetpoint msg;
};
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-ground: ground station streaming position references over a modelled link"};
  bool lockstep = false;
  double rate_hz = 50.0;
  uint64_t seed = 5;
  int domain = 0;
  std::string link_path, mission_path, pattern = "sine";
  flight::ground::PatternConfig pc;
  std::vector<double> start, direction;
  app.add_flag("--lockstep", lockstep, "publish one message per simulator step");
  app.add_option("--rate", rate_hz, "reference rate, Hz")->capture_default_str();
  app.add_option("--link", link_path, "link model to the vehicle (YAML with a 'link:' mapping, as flight-mocap's)");
  app.add_option("--mission", mission_path, "stream this mission's reference instead of a pattern");
  app.add_option("--pattern", pattern, "hold, line or sine")->capture_default_str();
  app.add_option("--start", start, "where the reference starts (and rests before --start-after), x y z")->expected(3);
  app.add_option("--direction", direction, "horizontal direction of travel, x y")->expected(2);
  app.add_option("--speed", pc.speed_mps, "speed along the direction, m/s")->capture_default_str();
  app.add_option("--amplitude", pc.amplitude_m, "sine: sideways amplitude, m")->capture_default_str();
  app.add_option("--period", pc.period_s, "sine: period, s")->capture_default_str();
  app.add_option("--start-after", pc.start_after_s, "the reference rests at --start this long, s")->capture_default_str();
  app.add_option("--seed", seed, "seed of the link's random draws");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  std::string relay_from;
  std::vector<double> offset;
  app.add_option("--relay-from", relay_from, "relay: follow this vehicle (its namespace) instead of a pattern");
  app.add_option("--offset", offset, "relay: where this vehicle flies from the master, x y z, m")->expected(3);
  CLI11_PARSE(app, argc, argv);
  spdlog::set_pattern("flight-ground [%l] %v");
  if (start.size() == 3) pc.start_m = {start[0], start[1], start[2]};
  if (direction.size() == 2) pc.direction = {direction[0], direction[1]};
  if (!flight::ground::parse_pattern_kind(pattern, pc.kind)) {
    spdlog::error("--pattern must be hold, line or sine");
    return 2;
  }
  if (auto e = flight::ground::check_pattern(pc); !e.empty()) {
    spdlog::error("{}", e);
    return 2;
  }
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0)) {
    spdlog::error("--rate must be in (0, 1000] Hz");
    return 2;
  }
  flight::mission::Mission mission;
  if (!mission_path.empty()) {
    if (auto e = flight::mission::Mission::load(mission_path, mission); !e.empty()) {
      spdlog::error("{}", e);
      return 2;
    }
  }
  flight::link::LinkConfig link_cfg;
  if (!link_path.empty()) {
    if (auto e = flight::link::load_link_config(link_path, link_cfg); !e.empty()) {
      spdlog::error("{}", e);
      return 2;
    }
  }
  if (!relay_from.empty()) {
    if (auto e = flight::dds::check_vehicle_name(relay_from); !e.empty()) {
      spdlog::error("--relay-from: {}", e);
      return 2;
    }
    if (!mission_path.empty()) {
      spdlog::error("--relay-from and --mission are two sources of the reference: give one");
      return 2;
    }
  }
  std::array<double, 3> relay_offset{0, 0, 0};
  if (offset.size() == 3) relay_offset = {offset[0], offset[1], offset[2]};
  for (double v : relay_offset)
    if (!std::isfinite(v)) {
      spdlog::error("--offset must be finite");
      return 2;
    }
  flight::link::LinkModel link(link_cfg, seed * 7919 + 29);
  const flight::ground::GroundPattern source(pc, mission_path.empty() ? nullptr : &mission);

  std::string err;
  flight::dds::stop_on_signals(g_stop);
  auto participant = flight::dds::Participant::create(flight::dds::domain_id(domain), "flight-ground", err);
  if (!participant) {
    spdlog::error("{}", err);
    return 4;
  }
  using flight::dds::QosKind;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  auto writer = participant->writer<fm::GroundSetpoint, fm::GroundSetpointPubSubType>(flight::dds::topic::ground_setpoint, stream, err);
  if (!writer) {
    spdlog::error("{}", err);
    return 4;
  }

  const auto period_ns = static_cast<uint64_t>(1e9 / rate_hz);
  uint64_t first_ns = 0, next_ns = 0;
  bool started = false, have_step = false;
  uint64_t newest_step = 0;
  uint32_t seq = 0;
  std::deque<InFlight> in_flight;  // by delivery time
  std::vector<fm::GroundSetpoint> sent_for_step;
  double max_distance = 0.0;
  const auto& st = link_cfg.range.station_m;
  // Relay: the master's estimates by step, and the follower's truth samples waiting for them.
  // Both readers' listener threads come through `m`.
  std::mutex m;
  std::map<uint64_t, fm::StateEstimate> master;
  std::deque<fm::PlantTruth> waiting;
  bool have_master = false;
  fm::StateEstimate newest_master;
  const bool relay = !relay_from.empty();

  // One truth sample in, what the link delivers by then out.
  auto answer = [&](const fm::PlantTruth& t, const fm::StateEstimate* lead) {
    newest_step = t.step();
    have_step = true;
    sent_for_step.clear();
    const uint64_t now = t.stamp_ns();
    const std::array<double, 3> vehicle{t.position_m()[0], t.position_m()[1], t.position_m()[2]};
    max_distance = std::max(max_distance, std::sqrt((vehicle[0] - st[0]) * (vehicle[0] - st[0]) +
                                                    (vehicle[1] - st[1]) * (vehicle[1] - st[1]) +
                                                    (vehicle[2] - st[2]) * (vehicle[2] - st[2])));
    if (!started) {
      started = true;
      first_ns = next_ns = now;
    }
    if (now >= next_ns) {
      next_ns += period_ns;
      if (next_ns <= now) next_ns = now + period_ns;
      auto r = source.at(static_cast<double>(now - first_ns) * 1e-9);
      if (lead) {
        for (int i = 0; i < 3; ++i) {
          r.position_m[i] = lead->position_m()[i] + relay_offset[i];
          r.velocity_mps[i] = lead->velocity_mps()[i];
        }
        r.yaw_rad = 0.0;
      }
      fm::GroundSetpoint g;
      g.stamp_ns(now);
      g.seq(seq++);
      g.valid(true);
      g.position_m(r.position_m);
      g.velocity_mps(r.velocity_mps);
      g.yaw_rad(r.yaw_rad);
      if (const auto at = link.transmit(now, vehicle)) {
        const auto pos = std::upper_bound(in_flight.begin(), in_flight.end(), *at,
                                          [](uint64_t d, const InFlight& x) { return d < x.deliver_ns; });
        in_flight.insert(pos, InFlight{*at, g});
      }
    }
    bool sent = false;
    while (!in_flight.empty() && in_flight.front().deliver_ns <= now) {
      fm::GroundSetpoint& g = in_flight.front().msg;
      g.step(t.step());
      writer->write(g);
      if (lockstep) sent_for_step.push_back(g);
      in_flight.pop_front();
      sent = true;
    }
    if (lockstep && !sent) {
      fm::GroundSetpoint tick;
      tick.stamp_ns(now);
      tick.step(t.step());
      tick.valid(false);
      writer->write(tick);
      sent_for_step.push_back(tick);
    }
  };
  // Answers the waiting truth samples whose master estimate is there (lockstep: of the same
  // step; real time: the newest). Without a master any waits for nothing.
  auto drain = [&] {
    while (!waiting.empty()) {
      const fm::PlantTruth& t = waiting.front();
      const fm::StateEstimate* lead = nullptr;
      if (relay) {
        if (lockstep) {
          const auto it = master.find(t.step());
          if (it == master.end()) return;
          lead = &it->second;
        } else {
          if (!have_master) return;
          lead = &newest_master;
        }
      }
      answer(t, lead);
      if (relay && lockstep) master.erase(master.begin(), master.upper_bound(t.step()));
      waiting.pop_front();
    }
  };
  // Runs on the DDS listener thread.
  auto on_truth = [&](const fm::PlantTruth& t) {
    std::lock_guard<std::mutex> l(m);
    if (lockstep && have_step && t.step() <= newest_step) {
      // The simulator sent a step again (its command was lost): answer it the same way.
      if (t.step() == newest_step)
        for (const auto& g : sent_for_step) writer->write(g);
      return;
    }
    if (lockstep && !waiting.empty() && t.step() <= waiting.back().step()) return;  // already waiting
    waiting.push_back(t);
    drain();
  };
  std::unique_ptr<flight::dds::Reader<fm::StateEstimate>> master_r;
  if (relay) {
    master_r = participant->reader_in<fm::StateEstimate, fm::StateEstimatePubSubType>(
        relay_from, flight::dds::topic::state_estimate, stream,
        [&](const fm::StateEstimate& e) {
          std::lock_guard<std::mutex> l(m);
          if (lockstep && have_step && e.step() <= newest_step) return;  // a repeated step already answered
          if (lockstep) master[e.step()] = e;
          newest_master = e;
          have_master = true;
          drain();
        },
        err);
    if (!master_r) {
      spdlog::error("{}", err);
      return 4;
    }
  }
  auto reader = participant->reader<fm::PlantTruth, fm::PlantTruthPubSubType>(flight::dds::topic::plant_truth, stream,
                                                                              on_truth, err);
  if (!reader) {
    spdlog::error("{}", err);
    return 4;
  }
  if (relay)
    spdlog::info("{} Hz, relaying {}'s position plus {} {} {} m", rate_hz, relay_from, relay_offset[0], relay_offset[1],
                 relay_offset[2]);
  else if (link_cfg.range.enabled)
    spdlog::info("{} Hz, station at {} {} {}, link range {:.0f} m", rate_hz, st[0], st[1], st[2],
                 flight::link::LinkModel::max_range_m(link_cfg.range));
  else
    spdlog::info("{} Hz", rate_hz);
  while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  participant->close(reader);
  if (master_r) participant->close(master_r);
  const auto& ls = link.stats();
  spdlog::info("link: {} references, {} delivered, lost {} (random {}, burst {}, out of range {}, outage {}); vehicle at most {:.1f} m from the station",
               ls.sent, ls.delivered, ls.lost(), ls.lost_random, ls.lost_burst, ls.lost_range, ls.lost_outage, max_distance);
  return 0;
}
