// flight-sitl: flies one simulated vehicle through every process and reports how well it flew.
//
// Starts flight-sim, flight-mocap, flight-estimator and flightd (each a separate process talking
// DDS on a domain of its own), flies a mission file, stops them all (also on Ctrl-C or when one
// dies), then prints per-phase tracking figures, writes them as JSON (--json) and draws the flight
// (--plot, SVG). Exits non-zero when the flight failed: a crash, a process that died, a mission
// that did not complete in time, or the flight's figures outside --max-hover-rms etc.
//
// --can IFACE flies the motors through CAN: flight-motors drives flight-sim's simulated DroneCAN
// ESCs on IFACE (vcan0, or udp:PORT where the kernel has no CAN), and MotorFeedback comes from the
// ESCs' Status. With --lockstep each step also waits for its RawCommand on the bus (the simulator
// pairs the (k+1)-th RawCommand transfer with step k; services/sim/raw_command_steps.hpp).
//
// --follow also starts flight-ground, which streams a reference (a pattern or --ground-mission)
// over --ground-link; flightd flies the mission, then follows that stream (flightd --follow)
// until it lands (a failsafe) or --duration simulated seconds have passed. The summary then
// holds flightd's events (every failsafe transition, from its log) and the vehicle's distance
// from the ground station (the link's range.station_m, else the origin).
//
// --vehicles N (N > 1) flies a formation in one run (seed 004, Fig. 1): flight-sim simulates
// all N plants (vehicle i in namespace "v<i>", starting i * --spacing along y) and one lockstep
// step waits for every vehicle's command; each vehicle has its own flight-mocap,
// flight-estimator and flightd (FLIGHT_VEHICLE=v<i>). All fly the mission from where they
// stand. With --follow the master v0 then follows flight-ground's stream, and each follower
// follows a flight-ground relay that sends it the master's position and velocity plus its
// offset over --formation-link. The summary adds each vehicle's figures, the smallest distance
// between any two vehicles (from PlantTruth), when it happened and how long it stayed under
// --safety-distance, and the plot shows every vehicle.
//
// Subscriptions: flight/plant_truth, flight/setpoint, flight/controller_status (each vehicle's)
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "flight/dds/domain_lease.hpp"
#include "flight/dds/lockstep.hpp"
#include "flight/dds/wait.hpp"
#include "flight/dds/participant.hpp"
#include "flight/dds/stop_signals.hpp"
#include "flight/dds/topics.hpp"
#include "flight/link/link_model.hpp"
#include "flight/mission/mission.hpp"
#include "flight/model/vehicle_model.hpp"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "flight_metrics.hpp"
#include "flight_plot.hpp"
#include "follow_report.hpp"
#include "formation_report.hpp"
#include "heli_flight.hpp"
#include "process_group.hpp"
#include "recording_check.hpp"

namespace fm = flight::msg;
namespace fs = std::filesystem;
using namespace flight::sitl;

namespace {

std::atomic<bool> g_stop{false};

fs::path self_dir() {
  std::error_code ec;
  auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : p.parent_path();
}

// Where models, missions and configs are: FLIGHT_DATA_DIR, the source tree next to a build tree,
// the installed share directory, or the source tree this binary was built from (a build tree
// anywhere else, cmake -B /tmp/b). Empty when none holds them.
fs::path data_dir() {
  if (const char* env = std::getenv("FLIGHT_DATA_DIR")) return env;
  for (const auto& c : {self_dir() / "../../deploy", self_dir() / "../share/flight", fs::path("/usr/share/flight"),
                        fs::path(FLIGHT_SOURCE_DEPLOY_DIR)})
    if (fs::exists(c / "models/quadrotor.yaml")) return fs::weakly_canonical(c);
  return {};
}

fs::path plugin_dir_default() {
  for (const auto& c : {self_dir() / "../plugins", self_dir() / "../lib/flight/plugins", fs::path("/usr/lib/flight/plugins")})
    if (fs::exists(c / "pid_cascade.so")) return fs::weakly_canonical(c);
  return self_dir() / "../plugins";
}

struct RefPoint {
  int64_t stamp_ns;
  std::array<double, 3> p;
  int phase;
};

// What flight-sitl hears from a follower of a formation (vehicle 0 has the full set below).
struct FollowerWatch {
  std::string ns;
  std::vector<TruthPoint> truth;
  std::vector<RefPoint> refs;
  std::map<int64_t, std::array<double, 3>> estimates;
  bool crashed = false, have_status = false, was_armed = false;
  fm::ControllerStatus status;
  std::unique_ptr<flight::dds::Reader<fm::PlantTruth>> truth_r;
  std::unique_ptr<flight::dds::Reader<fm::Setpoint>> sp_r;
  std::unique_ptr<flight::dds::Reader<fm::StateEstimate>> est_r;
  std::unique_ptr<flight::dds::Reader<fm::ControllerStatus>> status_r;
};

// Truth joined with the reference flightd tracked at the same time (same clock in both modes)
// and the newest estimate not after it; t_s from mission_t0.
// Control effort of one step: the RMS over the rotors of their speed less the hover speed.
double effort_radps(const fm::PlantTruth& t, double hover_radps) {
  double dev_sq = 0.0;
  const uint32_t n = std::min<uint32_t>(t.rotor_count(), 8);
  for (uint32_t i = 0; i < n; ++i) dev_sq += std::pow(t.rotor_speed_radps()[i] - hover_radps, 2);
  return n ? std::sqrt(dev_sq / n) : 0.0;
}

std::vector<Sample> join_samples(const std::vector<TruthPoint>& truth, std::vector<RefPoint>& refs,
                                 const std::map<int64_t, std::array<double, 3>>& estimates, int64_t& mission_t0) {
  std::sort(refs.begin(), refs.end(), [](const RefPoint& a, const RefPoint& b) { return a.stamp_ns < b.stamp_ns; });
  mission_t0 = 0;
  for (const auto& r : refs)
    if (r.phase >= 0) {
      mission_t0 = r.stamp_ns;
      break;
    }
  std::vector<Sample> samples;
  size_t j = 0;
  for (const auto& t : truth) {
    while (j + 1 < refs.size() && refs[j + 1].stamp_ns <= t.stamp_ns) ++j;
    if (refs.empty() || refs[j].stamp_ns > t.stamp_ns || t.stamp_ns < mission_t0) continue;
    Sample smp{static_cast<double>(t.stamp_ns - mission_t0) * 1e-9, t.p, refs[j].p, refs[j].phase, t.p, false,
               t.rotor_dev_radps};
    // The newest estimate not after the truth sample (same stamp in lockstep).
    auto e = estimates.upper_bound(t.stamp_ns);
    if (e != estimates.begin()) {
      smp.estimate = std::prev(e)->second;
      smp.has_estimate = true;
    }
    samples.push_back(smp);
  }
  return samples;
}

// A mission's goto positions and waypoints are world positions (take-off, hover, circle and
// land are relative to where the vehicle stands): a follower flies a copy moved by its offset,
// so that the formation flies the mission in formation. "" or why the copy was not written.
std::string write_shifted_mission(const std::string& from, const std::string& to, const std::array<double, 3>& offset) {
  try {
    YAML::Node root = YAML::LoadFile(from);
    for (auto item : root["items"]) {
      if (item["position_m"])
        for (int k = 0; k < 3; ++k) item["position_m"][k] = item["position_m"][k].as<double>() + offset[k];
      if (item["points"])
        for (auto pt : item["points"])
          for (int k = 0; k < 3; ++k) pt[k] = pt[k].as<double>() + offset[k];
    }
    std::ofstream f(to);
    f << root << "\n";
    return f ? std::string() : "cannot write " + to;
  } catch (const std::exception& e) {
    return from + ": " + e.what();
  }
}

// Replaces the value after `flag` in args (an option given once).
void set_arg(std::vector<std::string>& args, const std::string& flag, const std::string& value) {
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == flag) {
      args[i + 1] = value;
      return;
    }
  args.insert(args.end(), {flag, value});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-sitl: fly a simulated vehicle through every flightd process"};
  const fs::path found = data_dir();
  const fs::path data = found.empty() ? self_dir() / "../../deploy" : found;
  std::string model = (data / "models/quadrotor.yaml").string();
  std::string mission_path = (data / "missions/default.yaml").string();
  std::string config = (data / "config/flightd.yaml").string();
  std::string controller = "pid_cascade", params, json_path, plot_path, run_dir, record_path, plugin_dir = plugin_dir_default().string();
  bool lockstep = false, quiet = false;
  uint64_t seed = 1;
  int domain = -1;
  double timeout_s = 600, rate = 500, mocap_noise = 0.001, mocap_latency = 0.005;
  app.add_option("--model", model, "vehicle model file")->capture_default_str();
  app.add_option("--mission", mission_path, "mission file")->capture_default_str();
  app.add_option("--config", config, "flightd configuration file")->capture_default_str();
  app.add_option("--controller", controller, "controller plugin name or path")->capture_default_str();
  app.add_option("--params", params, "controller parameters file (YAML)");
  app.add_option("--plugin-dir", plugin_dir, "plugin directory")->capture_default_str();
  app.add_flag("--lockstep", lockstep, "the simulator owns time: deterministic, as fast as the machine allows");
  app.add_option("--seed", seed, "seed of every random source (sensor and mocap noise)");
  app.add_option("--json", json_path, "write the summary as JSON to this file");
  app.add_option("--plot", plot_path, "write an SVG plot of the flight (default: <run-dir>/flight.svg)");
  app.add_option("--run-dir", run_dir, "directory for the processes' logs (default: a new one under /tmp)");
  app.add_option("--domain", domain, "DDS domain id (default: derived from the process id)");
  app.add_option("--rate", rate, "control loop rate, Hz")->capture_default_str();
  app.add_option("--mocap-noise", mocap_noise, "motion-capture position noise std, m")->capture_default_str();
  app.add_option("--mocap-latency", mocap_latency, "motion-capture latency, s")->capture_default_str();
  app.add_option("--timeout", timeout_s, "give up after this much wall time, s")->capture_default_str();
  app.add_flag("-q,--quiet", quiet, "no progress lines");
  bool restart_flightd = false;
  app.add_flag("--restart-flightd", restart_flightd,
               "start flightd again 0.5 s after it ends mid-flight (without --autostart), as its systemd unit would; "
               "it keeps a resume file in the run directory and lands a vehicle it finds in the air");
  std::string can_if;
  double motor_timeout_s = 0.1;
  app.add_option("--can", can_if,
                 "fly through CAN: flight-motors and flight-sim's simulated DroneCAN ESCs on this interface (vcan0, or "
                 "udp:PORT); with --lockstep each step waits for its RawCommand on the bus too");
  app.add_option("--motor-timeout", motor_timeout_s,
                 "with --can: flight-motors' command timeout, s (lockstep: of simulated time, between commands)")
      ->capture_default_str();
  // A slow machine (an emulated guest) keeps the flight alive with a lower camera rate and a more
  // patient estimator; the defaults are what a vehicle uses.
  double mocap_rate = 0, mocap_timeout_s = 0;
  std::string mocap_link;
  bool no_delay_compensation = false;
  app.add_flag("--no-delay-compensation", no_delay_compensation, "the estimator fuses poses at arrival (comparison only)");
  app.add_option("--mocap-link", mocap_link, "link model between flight-mocap and the estimator (YAML, see lib/link)");
  app.add_option("--mocap-rate", mocap_rate, "motion-capture rate, Hz (default: flight-mocap's own)");
  app.add_option("--mocap-timeout", mocap_timeout_s, "the estimator's motion-capture timeout, s (default: its own)");
  bool follow = false, discovery_server = false;
  std::string ground_link, ground_mission, ground_pattern = "sine", setpoint_loss, trigger;
  double ground_speed = 1.0, ground_amplitude = 0.5, ground_period = 4.0, duration_s = 0, valid_without_mocap = 0;
  app.add_flag("--follow", follow, "start flight-ground and follow its stream after the mission");
  app.add_option("--ground-link", ground_link, "with --follow: link model between flight-ground and flightd (YAML, see lib/link)");
  app.add_option("--ground-mission", ground_mission, "with --follow: flight-ground streams this mission instead of a pattern");
  app.add_option("--ground-pattern", ground_pattern, "with --follow: hold, line or sine")->capture_default_str();
  app.add_option("--ground-speed", ground_speed, "with --follow: the pattern's speed, m/s")->capture_default_str();
  app.add_option("--ground-amplitude", ground_amplitude, "with --follow: the sine's amplitude, m")->capture_default_str();
  app.add_option("--ground-period", ground_period, "with --follow: the sine's period, s")->capture_default_str();
  app.add_option("--setpoint-loss", setpoint_loss, "flightd's failsafe.setpoint_loss: hover or hold_last");
  app.add_option("--trigger", trigger, "real time: flightd's trigger, timer or estimate (default: its config's)")
      ->check(CLI::IsMember({"timer", "estimate"}));
  // A loaded machine starves a SCHED_OTHER sensor path, and the SCHED_FIFO loop then waits on it
  // ("estimate stale"): real-time by default, where the privilege exists (each process says once
  // when it is refused, and runs on).
  int sensor_priority = 70;
  app.add_option("--sensor-priority", sensor_priority,
                 "real time: flight-sim's step loop and the DDS delivery threads of flight-sim, flight-mocap and "
                 "flight-estimator at this SCHED_FIFO priority (their --rt-priority; below flightd's); 0: SCHED_OTHER")
      ->check(CLI::Range(0, 79))
      ->capture_default_str();
  app.add_option("--duration", duration_s, "stop after this much simulated time, s (with --follow: not a failure)");
  app.add_option("--valid-without-mocap", valid_without_mocap, "the estimator keeps its IMU-only estimate valid this long without mocap, s");
  app.add_option("--record", record_path, "record every topic (PlantTruth included) to this MCAP file with flight-recorder");
  std::string record_compression;
  app.add_option("--record-compression", record_compression, "with --record: zstd (flight-recorder's default), lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  int vehicles = 1;
  double spacing_m = 2.0, safety_m = 1.0;
  std::string formation_link;
  app.add_option("--vehicles", vehicles, "fly this many vehicles in one run (a formation; v0 is the master)")
      ->check(CLI::Range(1, 32))
      ->capture_default_str();
  app.add_option("--spacing", spacing_m, "with --vehicles: distance between neighbours along y at the start, m")
      ->capture_default_str();
  app.add_option("--formation-link", formation_link,
                 "with --vehicles and --follow: link model of the master-to-follower relay (YAML, see lib/link)");
  app.add_flag("--discovery-server", discovery_server,
               "discover through a Fast DDS discovery server (started here) instead of multicast");
  std::string discovery_address = "127.0.0.1", vehicle_netns;
  app.add_option("--discovery-address", discovery_address, "with --discovery-server: the address it listens on")
      ->capture_default_str();
  app.add_option("--vehicle-netns", vehicle_netns,
                 "run vehicle i's onboard processes (flight-estimator, flightd) in network namespace PREFIX<i> "
                 "(ip netns), Fast DDS over UDPv4; the rest stays in this one (the ground)");
  app.add_option("--safety-distance", safety_m, "with --vehicles: the separation under which the summary reports a violation, m")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  // Options may name every file; a default that is not there is the one to explain.
  for (const std::string* f : {&model, &mission_path, &config})
    if (!fs::exists(*f)) {
      std::fprintf(stderr, "flight-sitl: %s does not exist%s\n", f->c_str(),
                   found.empty() ? "; its data (models, missions, config) was found neither beside this program, in "
                                   "../share/flight, /usr/share/flight nor in the source tree it was built from: set "
                                   "FLIGHT_DATA_DIR or name the file"
                                 : "");
      return 2;
    }
  // Everything started from here stops when this process dies, however it dies.
  setenv(flight::dds::kStopWithParentEnv, std::to_string(getpid()).c_str(), 1);
  // A flightd that ended without closing its participant leaves its shared-memory ports behind,
  // and the flightd started after it got no estimate through them (3 tries of 3). Restarted as the
  // units restart it, it talks UDP as the units do (deploy/etc/flight.env), unless told otherwise.
  if (restart_flightd) setenv("FLIGHT_DDS_TRANSPORT", "udp", 0);
  if (vehicles > 1) {
    if (!can_if.empty()) {
      std::cerr << "flight-sitl: --vehicles does not go with --can yet\n";
      return 2;
    }
    if (restart_flightd) {
      std::cerr << "flight-sitl: --vehicles does not go with --restart-flightd yet\n";
      return 2;
    }
    if (!(spacing_m > 0.0) || !(safety_m >= 0.0)) {
      std::cerr << "flight-sitl: --spacing must be positive and --safety-distance not negative\n";
      return 2;
    }
  }

  if (flight::model::model_file_kind(model) == "heli2dof") {
    // Seed 002's 2-DOF helicopter: a pitch/yaw step file through every process (heli_flight.hpp).
    HeliFlightOptions h;
    h.bin_dir = self_dir().string();
    h.model = model;
    h.steps_path = app.count("--mission") ? mission_path : (data / "missions/heli2dof_steps.yaml").string();
    h.controller = app.count("--controller") ? controller : "heli2dof_lpf_pid";
    h.config = config;
    h.params = params;
    h.plugin_dir = plugin_dir;
    h.json_path = json_path;
    h.lockstep = lockstep;
    h.quiet = quiet;
    h.seed = seed;
    h.rate = rate;
    h.mocap_noise = mocap_noise;
    h.mocap_latency = mocap_latency;
    h.timeout_s = timeout_s;
    h.trigger = trigger;
    h.sensor_priority = sensor_priority;
    // Refused rather than ignored: a flight that silently drops an option is not the one asked for.
    for (const char* unsupported : {"--follow", "--can", "--record", "--mocap-link", "--duration", "--vehicle-netns",
                                    "--mocap-rate", "--mocap-timeout", "--no-delay-compensation", "--valid-without-mocap",
                                    "--setpoint-loss", "--vehicles", "--motor-timeout", "--restart-flightd"})
      if (app.count(unsupported)) {
        std::cerr << "flight-sitl: " << unsupported << " is not available for a heli2dof model\n";
        return 2;
      }
    h.run_dir = run_dir.empty() ? "/tmp/flight-sitl-" + std::to_string(getpid()) : run_dir;
    fs::create_directories(h.run_dir);
    h.plot_path = plot_path.empty() ? (fs::path(h.run_dir) / "flight.svg").string() : plot_path;
    flight::dds::DomainLease lease(10, 39);
    h.own_domain = domain < 0 && std::getenv("FLIGHT_DOMAIN_ID") == nullptr;
    h.domain = domain >= 0 ? domain : flight::dds::domain_id(lease.domain());
    if (h.domain < 0) {
      std::cerr << "flight-sitl: every DDS domain id of 10..39 is in use on this host; pass --domain\n";
      return 4;
    }
    setenv("FLIGHT_DOMAIN_ID", std::to_string(h.domain).c_str(), 1);
    return fly_heli(h);
  }

  flight::mission::Mission mission;
  if (auto err = flight::mission::Mission::load(mission_path, mission); !err.empty()) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 2;
  }
  flight::link::LinkConfig ground_link_cfg;
  if (!ground_link.empty()) {
    if (auto e = flight::link::load_link_config(ground_link, ground_link_cfg); !e.empty()) {
      std::cerr << "flight-sitl: " << e << "\n";
      return 2;
    }
  }
  const std::array<double, 3> station = ground_link_cfg.range.station_m;
  flight::model::VehicleModel vehicle;
  if (auto err = flight::model::load_vehicle_model(model, vehicle); !err.empty()) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 2;
  }
  const double hover_radps = vehicle.hover_rotor_speed();  // the effort figure's zero
  if (run_dir.empty()) run_dir = "/tmp/flight-sitl-" + std::to_string(getpid());
  fs::create_directories(run_dir);
  if (plot_path.empty()) plot_path = (fs::path(run_dir) / "flight.svg").string();
  // A domain of its own, so that two launchers (or tests) side by side never see each other:
  // FLIGHT_DOMAIN_ID if set, else the first free id of 10..39 on this host.
  // A stalled start may move the flight to a fresh domain, but only a domain this process chose.
  const bool own_domain = domain < 0 && std::getenv("FLIGHT_DOMAIN_ID") == nullptr;
  int flight_lock_fd = -1;  // held to the end: one flight-sitl per chosen domain on this host
  auto lease = std::make_unique<flight::dds::DomainLease>(10, 39);
  if (domain < 0) domain = flight::dds::domain_id(lease->domain());
  if (domain < 0) {
    std::cerr << "flight-sitl: every DDS domain id of 10..39 is in use on this host; pass --domain\n";
    return 4;
  }
  setenv("FLIGHT_DOMAIN_ID", std::to_string(domain).c_str(), 1);

  // Each vehicle on a network of its own (as on separate hosts): its onboard processes run in a
  // network namespace the caller made, and reach the ground's (sim, mocap, recorder, this one)
  // over UDP. Fast DDS's shared memory would bypass those links (/dev/shm is one for all), so it
  // is off for every participant of the flight.
  std::string ip_tool;
  if (!vehicle_netns.empty()) {
    for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
      if (fs::exists(p)) {
        ip_tool = p;
        break;
      }
    if (ip_tool.empty()) {
      std::cerr << "flight-sitl: --vehicle-netns needs the ip tool (Debian package iproute2)\n";
      return 2;
    }
    for (int v = 0; v < vehicles; ++v)
      if (!fs::exists("/run/netns/" + vehicle_netns + std::to_string(v))) {
        std::cerr << "flight-sitl: no network namespace " << vehicle_netns << v << " (ip netns add; tests/net/netns_formation.sh "
                  << "makes a set)\n";
        return 2;
      }
    setenv("FLIGHT_DDS_TRANSPORT", "udp", 1);
  }
  // The command that starts process `name` of vehicle v: onboard ones inside its namespace.
  auto placed = [&](const std::string& name, std::vector<std::string> args, int v) {
    if (!vehicle_netns.empty() && (name == "flightd" || name == "flight-estimator"))
      args.insert(args.begin(), {ip_tool, "netns", "exec", vehicle_netns + std::to_string(v)});
    return args;
  };

  // A discovery server instead of multicast (networks that drop multicast, or many vehicles):
  // every participant of the flight, this one included, is its client through the environment
  // Fast DDS reads at participant creation. One server per leased domain, on a port of its own.
  ProcessGroup discovery;
  if (discovery_server) {
    const std::string where = discovery_address + ":" + std::to_string(11811 + domain);
    const std::string log = (fs::path(run_dir) / "discovery-server.log").string();
    if (auto e = discovery.spawn("fast-discovery-server", {"/usr/bin/fast-discovery-server", "-i", "0", "-l", discovery_address,
                                                           "-p", std::to_string(11811 + domain)},
                                 log);
        !e.empty()) {
      std::cerr << "flight-sitl: --discovery-server: " << e << " (Debian package fastdds-tools)\n";
      return 3;
    }
    const bool up = flight::dds::wait_until([&] { return tail_of(log, 20).find("Server is running") != std::string::npos; },
                                            std::chrono::seconds(10), &g_stop);
    if (!up || discovery.poll()) {
      std::cerr << "flight-sitl: the discovery server did not start; its log ends:\n" << tail_of(log, 8);
      return 3;
    }
    setenv("ROS_DISCOVERY_SERVER", where.c_str(), 1);
    std::printf("flight-sitl: discovery through the server at %s\n", where.c_str());
  }

  std::string err;
  flight::dds::stop_on_signals(g_stop);
  auto participant = flight::dds::Participant::create(domain, "flight-sitl", err);
  if (!participant) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 4;
  }
  using flight::dds::QosKind;
  namespace topic = flight::dds::topic;
  const QosKind stream = lockstep ? QosKind::lockstep : QosKind::sensor;
  std::mutex m;
  std::vector<TruthPoint> truth;
  std::vector<RefPoint> refs;
  bool crashed = false;
  fm::ControllerStatus status;
  bool have_status = false;
  // --restart-flightd: flightds that ended; a late status of theirs must not be taken for the
  // new one's.
  std::set<uint64_t> ended_flightds;
  std::vector<fm::ControllerStatus> swap_reports;  // one status per settled swap (refused, rolled back, switched)
  uint64_t last_swap_seq = 0;
  int64_t first_truth_wall = 0, last_truth_wall = 0;
  auto wall_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  // Vehicle 0: this process's own namespace when alone (FLIGHT_VEHICLE, usually none), "v0" in
  // a formation.
  const std::string ns0 = vehicles > 1 ? flight::dds::formation_vehicle(0) : participant->vehicle();
  std::map<int64_t, std::array<double, 3>> estimates;  // by stamp: what flightd believed
  // Through CAN, MotorFeedback is flight-motors' account of what the ESCs said.
  uint64_t fb_count = 0;
  uint32_t fb_online_all = 0xFFFFFFFFu, fb_faults = 0, fb_last_online = 0;
  double fb_speed_sum = 0;
  std::vector<std::unique_ptr<FollowerWatch>> followers;
  for (int v = 1; v < vehicles; ++v) {
    followers.push_back(std::make_unique<FollowerWatch>());
    followers.back()->ns = flight::dds::formation_vehicle(v);
  }
  std::unique_ptr<flight::dds::Reader<fm::PlantTruth>> truth_r;
  std::unique_ptr<flight::dds::Reader<fm::Setpoint>> sp_r;
  std::unique_ptr<flight::dds::Reader<fm::StateEstimate>> est_r;
  std::unique_ptr<flight::dds::Reader<fm::ControllerStatus>> status_r;
  std::unique_ptr<flight::dds::Reader<fm::MotorFeedback>> fb_r;
  // What this process hears of the flight, on `participant`; made again with it when a stalled
  // start moves the flight to another domain. False (err filled) if a reader cannot be made.
  auto open_readers = [&]() -> bool {
    truth_r = participant->reader_in<fm::PlantTruth, fm::PlantTruthPubSubType>(
        ns0, topic::plant_truth, stream,
        [&](const fm::PlantTruth& t) {
          std::lock_guard<std::mutex> l(m);
          // A step sent again (lockstep's answer to a lost sample) is counted once.
          if (!truth.empty() && static_cast<int64_t>(t.stamp_ns()) <= truth.back().stamp_ns) return;
          truth.push_back({static_cast<int64_t>(t.stamp_ns()), {t.position_m()[0], t.position_m()[1], t.position_m()[2]},
                           effort_radps(t, hover_radps)});
          crashed = crashed || t.crashed();
          last_truth_wall = wall_ns();
          if (!first_truth_wall) first_truth_wall = last_truth_wall;
        },
        err);
    sp_r = participant->reader_in<fm::Setpoint, fm::SetpointPubSubType>(
        ns0, topic::setpoint, stream,
        [&](const fm::Setpoint& s) {
          std::lock_guard<std::mutex> l(m);
          if (!refs.empty() && static_cast<int64_t>(s.stamp_ns()) <= refs.back().stamp_ns) return;
          refs.push_back({static_cast<int64_t>(s.stamp_ns()), {s.position_m()[0], s.position_m()[1], s.position_m()[2]}, s.phase()});
        },
        err);
    est_r = participant->reader_in<fm::StateEstimate, fm::StateEstimatePubSubType>(
        ns0, topic::state_estimate, stream,
        [&](const fm::StateEstimate& e) {
          std::lock_guard<std::mutex> l(m);
          estimates[static_cast<int64_t>(e.stamp_ns())] = {e.position_m()[0], e.position_m()[1], e.position_m()[2]};
        },
        err);
    status_r = participant->reader_in<fm::ControllerStatus, fm::ControllerStatusPubSubType>(
        ns0, topic::controller_status, QosKind::command,
        [&](const fm::ControllerStatus& s) {
          std::lock_guard<std::mutex> l(m);
          if (ended_flightds.count(s.instance_id())) return;
          status = s;
          have_status = true;
          if (s.swap_seq() > last_swap_seq) {
            last_swap_seq = s.swap_seq();
            if (s.swap_final()) swap_reports.push_back(s);
          }
        },
        err);
    if (!can_if.empty()) fb_r = participant->reader<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(
        topic::motor_feedback, QosKind::sensor,
        [&](const fm::MotorFeedback& f) {
          std::lock_guard<std::mutex> l(m);
          ++fb_count;
          fb_faults |= f.fault_flags();
          fb_last_online = f.online_mask();
          if (fb_count > 50) fb_online_all &= f.online_mask();  // after the ESCs have all reported once
          for (uint32_t i = 0; i < f.count() && i < 8; ++i) fb_speed_sum += f.rotor_speed_radps()[i] / f.count();
        },
        err);
    if (!truth_r || !sp_r || !status_r || !est_r || (!can_if.empty() && !fb_r)) return false;
    for (auto& fw : followers) {
      FollowerWatch& w = *fw;
      w.truth_r = participant->reader_in<fm::PlantTruth, fm::PlantTruthPubSubType>(
          w.ns, topic::plant_truth, stream,
          [&m, &w, hover_radps](const fm::PlantTruth& t) {
            std::lock_guard<std::mutex> l(m);
            if (!w.truth.empty() && static_cast<int64_t>(t.stamp_ns()) <= w.truth.back().stamp_ns) return;
            w.truth.push_back({static_cast<int64_t>(t.stamp_ns()), {t.position_m()[0], t.position_m()[1], t.position_m()[2]},
                               effort_radps(t, hover_radps)});
            w.crashed = w.crashed || t.crashed();
          },
          err);
      w.sp_r = participant->reader_in<fm::Setpoint, fm::SetpointPubSubType>(
          w.ns, topic::setpoint, stream,
          [&m, &w](const fm::Setpoint& sp) {
            std::lock_guard<std::mutex> l(m);
            if (!w.refs.empty() && static_cast<int64_t>(sp.stamp_ns()) <= w.refs.back().stamp_ns) return;
            w.refs.push_back({static_cast<int64_t>(sp.stamp_ns()), {sp.position_m()[0], sp.position_m()[1], sp.position_m()[2]}, sp.phase()});
          },
          err);
      w.est_r = participant->reader_in<fm::StateEstimate, fm::StateEstimatePubSubType>(
          w.ns, topic::state_estimate, stream,
          [&m, &w](const fm::StateEstimate& e) {
            std::lock_guard<std::mutex> l(m);
            w.estimates[static_cast<int64_t>(e.stamp_ns())] = {e.position_m()[0], e.position_m()[1], e.position_m()[2]};
          },
          err);
      w.status_r = participant->reader_in<fm::ControllerStatus, fm::ControllerStatusPubSubType>(
          w.ns, topic::controller_status, QosKind::command,
          [&m, &w](const fm::ControllerStatus& st) {
            std::lock_guard<std::mutex> l(m);
            w.status = st;
            w.have_status = true;
          },
          err);
      if (!w.truth_r || !w.sp_r || !w.est_r || !w.status_r) return false;
    }
    return true;
  };
  auto close_readers = [&] {
    participant->close(truth_r);
    participant->close(sp_r);
    participant->close(status_r);
    participant->close(est_r);
    if (fb_r) participant->close(fb_r);
    for (auto& w : followers) {
      participant->close(w->truth_r);
      participant->close(w->sp_r);
      participant->close(w->est_r);
      participant->close(w->status_r);
    }
  };
  if (!open_readers()) {
    std::cerr << "flight-sitl: " << err << "\n";
    return 4;
  }

  const fs::path bin = self_dir();
  const std::string seed_s = std::to_string(seed);
  std::string dom_s = std::to_string(domain);
  std::vector<std::pair<std::string, std::vector<std::string>>> procs = {
      {"flight-sim", {(bin / "flight-sim").string(), "--model", model, "--seed", seed_s, "--step-rate", std::to_string(rate),
                      "--physics-rate", std::to_string(2 * rate), "--domain", dom_s}},
      {"flight-mocap", {(bin / "flight-mocap").string(), "--seed", std::to_string(seed + 1000), "--position-noise",
                        std::to_string(mocap_noise), "--latency", std::to_string(mocap_latency), "--domain", dom_s}},
      {"flight-estimator", {(bin / "flight-estimator").string(), "--domain", dom_s}},
      {"flightd", {(bin / "flightd").string(), "--config", config, "--model", model, "--controller", controller,
                   "--plugin-dir", plugin_dir, "--mission", mission_path, "--autostart", "--rate", std::to_string(rate),
                   "--domain", dom_s}},
  };
  if (!params.empty()) procs[3].second.insert(procs[3].second.end(), {"--params", params});
  if (restart_flightd) procs[3].second.insert(procs[3].second.end(), {"--resume-file", (fs::path(run_dir) / "flightd.resume").string()});
  if (mocap_rate > 0) {
    procs[1].second.insert(procs[1].second.end(), {"--rate", std::to_string(mocap_rate)});
    procs[2].second.insert(procs[2].second.end(), {"--mocap-rate", std::to_string(mocap_rate)});
  }
  if (no_delay_compensation) procs[2].second.push_back("--no-delay-compensation");
  if (!mocap_link.empty()) procs[1].second.insert(procs[1].second.end(), {"--link", mocap_link});
  if (mocap_timeout_s > 0) procs[2].second.insert(procs[2].second.end(), {"--mocap-timeout", std::to_string(mocap_timeout_s)});
  if (valid_without_mocap > 0) procs[2].second.insert(procs[2].second.end(), {"--valid-without-mocap", std::to_string(valid_without_mocap)});
  if (!setpoint_loss.empty()) procs[3].second.insert(procs[3].second.end(), {"--setpoint-loss", setpoint_loss});
  if (!trigger.empty()) procs[3].second.insert(procs[3].second.end(), {"--trigger", trigger});
  if (sensor_priority > 0 && !lockstep)
    for (int i = 0; i < 3; ++i) procs[i].second.insert(procs[i].second.end(), {"--rt-priority", std::to_string(sensor_priority)});
  if (follow) {
    procs[3].second.push_back("--follow");
    // The stream rests where the mission leaves the vehicle until the mission is over.
    const auto end = mission.reference(mission.duration_s(), {0, 0, 0}).position_m;
    std::vector<std::string> g = {(bin / "flight-ground").string(), "--seed", std::to_string(seed + 2000), "--domain", dom_s,
                                  "--start", std::to_string(end[0]), std::to_string(end[1]), std::to_string(end[2]),
                                  "--start-after", std::to_string(mission.duration_s()), "--pattern", ground_pattern,
                                  "--speed", std::to_string(ground_speed), "--amplitude", std::to_string(ground_amplitude),
                                  "--period", std::to_string(ground_period)};
    if (!ground_link.empty()) g.insert(g.end(), {"--link", ground_link});
    if (!ground_mission.empty()) g.insert(g.end(), {"--mission", ground_mission});
    procs.push_back({"flight-ground", g});
  }
  if (!can_if.empty()) {
    procs[0].second.insert(procs[0].second.end(), {"--esc-can", can_if});
    procs.push_back({"flight-motors", {(bin / "flight-motors").string(), "--interface", can_if, "--model", model, "--domain", dom_s,
                                       "--command-timeout", std::to_string(motor_timeout_s),
                                       "--stats-json", (fs::path(run_dir) / "motors-stats.json").string()}});
  }
  if (lockstep) {
    for (auto& p : procs) p.second.push_back("--lockstep");
    // mocap and us, and the recorder: in lockstep the sim waits until all have matched
    procs[0].second.insert(procs[0].second.end(),
                           {"--wait-truth-readers", std::to_string(2 + (record_path.empty() ? 0 : 1) + (follow ? 1 : 0))});
  }

  if (vehicles > 1)
    procs[0].second.insert(procs[0].second.end(), {"--vehicles", std::to_string(vehicles), "--spacing", std::to_string(spacing_m)});
  ProcessGroup recorder, group;
  // A recorder on a loaded machine can be seconds behind when the flight ends: its publishers
  // wait on SIGTERM for its acknowledgments (~Participant), up to a minute (a caller's own
  // FLIGHT_DDS_DRAIN_S stands), and are given the time before they are killed.
  if (!record_path.empty()) setenv("FLIGHT_DDS_DRAIN_S", "60", 0);
  const double stop_grace_s =
      record_path.empty() ? 3.0 : 5.0 + static_cast<double>(flight::dds::Participant::drain_limit().count()) * 1e-3;
  std::string recording_stopped;  // why the recorder ended before the flight did
  // Starts every process of the flight; 0, or flight-sitl's exit code.
  auto start_processes = [&]() -> int {
    // The recorder has a group of its own: it starts first and stops last, so that it holds
    // everything the others published.
    if (!record_path.empty()) {
      std::vector<std::string> rargs = {(bin / "flight-recorder").string(), "record", "--out", record_path, "--domain", dom_s,
                                        "--model", model, "--controller", controller};
      if (!params.empty()) rargs.insert(rargs.end(), {"--params", params});
      if (!record_compression.empty()) rargs.insert(rargs.end(), {"--compression", record_compression});
      if (lockstep) rargs.push_back("--lockstep");
      // Below the sensor path: it must not delay the flight, only keep up with it.
      else if (sensor_priority > 10) rargs.insert(rargs.end(), {"--rt-priority", std::to_string(sensor_priority - 10)});
      // A formation goes into one file, each vehicle's topics under its namespace.
      if (vehicles > 1) {
        rargs.push_back("--vehicles");
        for (int v = 0; v < vehicles; ++v) rargs.push_back(flight::dds::formation_vehicle(v));
      }
      if (auto e = recorder.spawn("flight-recorder", rargs, (fs::path(run_dir) / "flight-recorder.log").string()); !e.empty()) {
        std::cerr << "flight-sitl: " << e << "\n";
        return 3;
      }
      // In real time nothing waits for it; give discovery a moment so that take-off is recorded.
      if (!lockstep) std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    if (vehicles > 1) {
      // flight-sim is the world; every other process is one vehicle's and runs once per vehicle,
      // in its namespace, with seeds of its own.
      if (auto e = group.spawn(procs[0].first, procs[0].second, (fs::path(run_dir) / (procs[0].first + ".log")).string()); !e.empty()) {
        std::cerr << "flight-sitl: " << e << "\n";
        return 3;
      }
      for (int v = 0; v < vehicles; ++v) {
        const std::string ns = flight::dds::formation_vehicle(v);
        setenv("FLIGHT_VEHICLE", ns.c_str(), 1);
        for (size_t i = 1; i < procs.size(); ++i) {
          auto args = procs[i].second;
          const std::string& name = procs[i].first;
          if (name == "flight-mocap") set_arg(args, "--seed", std::to_string(seed + 1000 + 100 * v));
          if (name == "flightd" && v > 0) {
            const std::string shifted = (fs::path(run_dir) / ("mission-" + ns + ".yaml")).string();
            if (auto e = write_shifted_mission(mission_path, shifted, {0.0, v * spacing_m, 0.0}); !e.empty()) {
              std::cerr << "flight-sitl: " << e << "\n";
              return 2;
            }
            set_arg(args, "--mission", shifted);
          }
          if (name == "flight-ground") {
            set_arg(args, "--seed", std::to_string(seed + 2000 + 100 * v));
            if (v > 0) {
              // A follower's station is the master: its position plus this follower's offset.
              args.insert(args.end(), {"--relay-from", flight::dds::formation_vehicle(0), "--offset", "0",
                                       std::to_string(v * spacing_m), "0"});
              for (size_t a = 0; a + 1 < args.size(); ++a)
                if (args[a] == "--link" || args[a] == "--mission") {
                  args.erase(args.begin() + static_cast<long>(a), args.begin() + static_cast<long>(a) + 2);
                  a = 0;
                }
              if (!formation_link.empty()) args.insert(args.end(), {"--link", formation_link});
            }
          }
          const std::string tag = name + "-" + ns;
          if (auto e = group.spawn(tag, placed(name, args, v), (fs::path(run_dir) / (tag + ".log")).string()); !e.empty()) {
            std::cerr << "flight-sitl: " << e << "\n";
            return 3;
          }
        }
      }
      unsetenv("FLIGHT_VEHICLE");
    } else {
      for (const auto& [name, args] : procs) {
        if (auto e = group.spawn(name, placed(name, args, 0), (fs::path(run_dir) / (name + ".log")).string()); !e.empty()) {
          std::cerr << "flight-sitl: " << e << "\n";
          return 3;
        }
      }
    }
    return 0;
  };
  // On a domain the caller chose, another flight may be there already (a second flight-sitl on
  // the same --domain). Two flights on one domain fly on each other's estimates and commands, so
  // this one refuses to start. On this host a lock file says so at once, even for two launchers
  // started at the same instant (each listening for the other's writers, both had heard nothing
  // and both flew); from another host, its writers match this process's readers within discovery.
  if (!own_domain) {
    const std::string lock_path = "/tmp/flight-sitl-domain-" + std::to_string(domain) + ".lock";
    flight_lock_fd = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (flight_lock_fd >= 0 && flock(flight_lock_fd, LOCK_EX | LOCK_NB) != 0) {
      std::fprintf(stderr,
                   "flight-sitl: another flight-sitl on this host is flying on DDS domain %d (it holds %s): refusing to fly "
                   "a second one on it; choose another --domain\n",
                   domain, lock_path.c_str());
      return 4;
    }
  }
  if (!own_domain && !discovery_server) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (std::chrono::steady_clock::now() < until && !g_stop.load()) {
      const int heard = truth_r->matched() + sp_r->matched() + est_r->matched() + status_r->matched();
      if (heard > 0) {
        std::fprintf(stderr,
                     "flight-sitl: DDS domain %d already carries a flight (%d of its writers matched this launcher's "
                     "readers before it started anything): refusing to fly a second one on it; choose another --domain\n",
                     domain, heard);
        return 4;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  if (const int rc = start_processes(); rc != 0) return rc;
  std::printf("flight-sitl: mission '%s' (%.0f s) with %s, %s, seed %llu, DDS domain %d, logs in %s\n",
              mission.name().c_str(), mission.duration_s(), controller.c_str(), lockstep ? "lockstep" : "real time",
              static_cast<unsigned long long>(seed), domain, run_dir.c_str());
  if (vehicles > 1)
    std::printf("flight-sitl: %d vehicles v0..v%d, %.2f m apart along y; v0 is the master\n", vehicles, vehicles - 1, spacing_m);
  std::fflush(stdout);

  std::string failure;
  constexpr int kMaxStarts = 3;
  int starts = 1;
  const auto wall_start = std::chrono::steady_clock::now();
  auto start_wall = wall_start;  // of the current start
  // flight-sim waits this long for its neighbours before it reports a stalled start itself.
  const double sim_discovery_s = 30.0 + 5.0 * (vehicles - 1);
  const double sim_limit_s = duration_s > 0 ? duration_s : mission.duration_s() + 30.0;
  bool was_armed = false, duration_reached = false;
  // --restart-flightd: each time flightd ended mid-flight and was started again.
  struct FlightdRestart {
    std::string exit, log;
    int64_t exit_stamp_ns = 0;  // the newest truth when its end was noticed
    double z_m = 0.0;
  };
  constexpr int kMaxFlightdRestarts = 3;
  std::vector<FlightdRestart> restarts;
  double next_progress_s = 0.0;
  bool complete = false;
  // A start that stalled is made again from nothing (new processes, new participants). In
  // lockstep nothing has been simulated before step 0 is answered, so the flight is the same
  // one. 0, or flight-sitl's exit code if the processes cannot be started again.
  auto start_again = [&]() -> int {
    end_stalled_start(
        {&group, &recorder}, starts,
        [&] {
          int n = truth_r->matched() + sp_r->matched() + status_r->matched() + est_r->matched();
          for (const auto& w : followers) n += w->truth_r->matched() + w->sp_r->matched() + w->est_r->matched() + w->status_r->matched();
          return n;
        },
        g_stop);
    // On a domain of its own (a start made again on the same domain once lost its truth stream
    // to this process mid-flight); not with a discovery server, whose port goes with the
    // domain, nor on a domain the caller chose.
    if (own_domain && !discovery_server) {
      if (!move_to_fresh_domain(participant, "flight-sitl", lease, domain, procs, close_readers, open_readers, err)) {
        std::cerr << "flight-sitl: " << err << "\n";
        return 4;
      }
      dom_s = std::to_string(domain);
    }
    std::printf("flight-sitl: start %d of %d, on DDS domain %d\n", starts + 1, kMaxStarts, domain);
    std::fflush(stdout);
    {
      std::lock_guard<std::mutex> l(m);
      truth.clear();
      refs.clear();
      estimates.clear();
      have_status = false;
      first_truth_wall = last_truth_wall = 0;
      for (auto& w : followers) {
        w->truth.clear();
        w->refs.clear();
        w->estimates.clear();
        w->have_status = false;
      }
    }
    ++starts;
    start_wall = std::chrono::steady_clock::now();
    return start_processes();
  };
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (g_stop.load()) {
      failure = "interrupted";
      break;
    }
    if (const Child* c = group.poll()) {
      // Fast DDS 2.9 with DDS-Security now and then leaves one pair of participants unmatched for
      // good on a loaded machine (a handshake that never completes; about one secured start in
      // ten under full CPU load); flight-sim then gives up waiting and says so.
      if (lockstep && c->name == "flight-sim" && WIFEXITED(c->status) &&
          WEXITSTATUS(c->status) == flight::dds::kExitStartStalled && starts < kMaxStarts) {
        std::printf("flight-sitl: the flight did not get going (start %d of %d); starting every process again:\n%s",
                    starts, kMaxStarts, failure_report(group, *c, 3).c_str());
        std::fflush(stdout);
        if (const int rc = start_again(); rc != 0) return rc;
        continue;
      }
      if (restart_flightd && c->name == "flightd" && static_cast<int>(restarts.size()) < kMaxFlightdRestarts) {
        // As flightd.service would (Restart=always, RestartSec=500ms); without --autostart, as the
        // installed configuration has none: the new flightd flies only what its resume file says.
        FlightdRestart r;
        r.exit = describe_exit(c->status);
        {
          std::lock_guard<std::mutex> l(m);
          r.exit_stamp_ns = truth.empty() ? 0 : truth.back().stamp_ns;
          r.z_m = truth.empty() ? 0.0 : truth.back().p[2];
          if (have_status) ended_flightds.insert(status.instance_id());
          have_status = false;
          was_armed = false;  // the new flightd starts disarmed; its resume arms it again
        }
        r.log = (fs::path(run_dir) / ("flightd.restart-" + std::to_string(restarts.size() + 1) + ".log")).string();
        std::printf("flight-sitl: flightd %s at z = %.2f m; starting it again in 0.5 s, as its unit would\n", r.exit.c_str(), r.z_m);
        std::fflush(stdout);
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        auto args = procs[3].second;
        std::erase(args, std::string("--autostart"));
        if (auto e = group.spawn("flightd", placed("flightd", args, 0), r.log); !e.empty()) {
          failure = "flightd could not be started again: " + e;
          break;
        }
        restarts.push_back(r);
        continue;
      }
      failure = failure_report(group, *c);
      break;
    }
    if (const Child* c = recorder.poll()) {
      bool stepped = false;
      {
        std::lock_guard<std::mutex> l(m);
        stepped = !truth.empty();
      }
      // Before the first step nothing has flown, and a lockstep flight would wait for it: a
      // recorder that cannot even start (an unwritable path) ends the run there.
      if (!stepped) {
        failure = c->name + " " + describe_exit(c->status) + "; its log ends:\n" + tail_of(c->log_path, 8);
        break;
      }
      // A recording that ends (its disk full) must not end the flight: it flies on, and the
      // result says the recording is incomplete.
      recording_stopped = "flight-recorder " + describe_exit(c->status) + " during the flight";
      std::printf("flight-sitl: the recording stopped (%s); the flight goes on. Its log ends:\n%s", recording_stopped.c_str(),
                  tail_of(c->log_path, 4).c_str());
      std::fflush(stdout);
    }
    // A start can also stall where no process notices: one that never gets past creating its
    // participant cannot report anything, and flight-sim, if it is that one, never starts the
    // wait it would give up on. Seen in a full test run: three flights with every process
    // running and not one step simulated until the wall-clock timeout. When flight-sim should
    // long since have either stepped or given up, the start is made again. In real time too:
    // flight-sim publishes PlantTruth from its first step on and waits for nobody, so none in
    // 45 s means it is the one stuck, and nothing has flown yet (seen once, through CAN).
    if (starts < kMaxStarts &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count() > sim_discovery_s + 15.0) {
      bool stepped = false;
      {
        std::lock_guard<std::mutex> l(m);
        stepped = !truth.empty();
      }
      if (!stepped) {
        std::printf("flight-sitl: no step simulated %.0f s after start %d of %d, and nobody said why; starting every "
                    "process again:\n%s",
                    sim_discovery_s + 15.0, starts, kMaxStarts, running_report(group).c_str());
        std::fflush(stdout);
        if (const int rc = start_again(); rc != 0) return rc;
        continue;
      }
    }
    double sim_t = 0.0, z = 0.0;
    int phase = -1;
    {
      std::lock_guard<std::mutex> l(m);
      if (!truth.empty()) {
        sim_t = static_cast<double>(truth.back().stamp_ns - truth.front().stamp_ns) * 1e-9;
        z = truth.back().p[2];
      }
      if (!refs.empty()) phase = refs.back().phase;
      if (crashed) {
        failure = "the vehicle crashed";
        break;
      }
      std::string follower_failure;
      bool followers_complete = true;
      for (auto& w : followers) {
        if (w->crashed && follower_failure.empty()) follower_failure = w->ns + " crashed";
        if (w->have_status && w->status.armed()) w->was_armed = true;
        if (w->have_status && w->was_armed && !w->status.armed() && !w->status.mission_complete() && follower_failure.empty())
          follower_failure = w->ns + " disarmed before the mission completed: " + std::string(w->status.last_event().data());
        followers_complete = followers_complete && w->have_status && w->status.mission_complete() && !w->status.armed();
      }
      if (!follower_failure.empty()) {
        failure = follower_failure;
        break;
      }
      if (have_status && status.mission_complete() && !status.armed() && followers_complete) {
        complete = true;
        break;
      }
      if (have_status && status.armed()) was_armed = true;
      // A restarted flightd that resumed in the fallback and is disarmed again has landed: its
      // first status can come after that (the restart's discovery under load), so its armed
      // moment may never be seen.
      if (!restarts.empty() && have_status && !status.armed() && status.fallbacks() > 0) was_armed = true;
      // In a formation the master may land and disarm, its mission complete, before a follower
      // has; that is waited out, not a failure.
      if (have_status && was_armed && !status.armed() && !status.mission_complete()) {
        // A failsafe that ended in a landing: nothing more will happen.
        failure = "disarmed before the mission completed: " + std::string(status.last_event().data());
        break;
      }
    }
    if (!quiet && sim_t >= next_progress_s) {
      const std::string name = phase >= 0 && phase < static_cast<int>(mission.items().size()) ? mission.items()[phase].name : "-";
      std::printf("  t = %5.1f s  phase %-10s z = %5.2f m\n", sim_t, name.c_str(), z);
      std::fflush(stdout);
      next_progress_s += 5.0;
    }
    if (sim_t > sim_limit_s) {
      duration_reached = true;
      if (!(follow && duration_s > 0))
        failure = duration_s > 0 ? "mission did not complete within --duration" : "mission did not complete within its duration + 30 s of simulated time";
      break;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() > timeout_s) {
      failure = "wall-clock timeout; the processes still running:\n" + running_report(group);
      break;
    }
  }
  // Stopped before the recorder, which gets everything they hand over while they drain.
  auto killed = group.stop(stop_grace_s);
  // The discovery server is part of what the flight cost; the matches it made outlive it.
  discovery.stop();
  // Every child has been waited for: RUSAGE_CHILDREN is what all of them cost.
  rusage ru_children{}, ru_self{};
  getrusage(RUSAGE_CHILDREN, &ru_children);
  getrusage(RUSAGE_SELF, &ru_self);
  auto cpu_s = [](const rusage& r) {
    return static_cast<double>(r.ru_utime.tv_sec + r.ru_stime.tv_sec) + 1e-6 * static_cast<double>(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  };
  if (!record_path.empty()) {
    // Reliable samples still in flight from the processes that just stopped.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto rk = recorder.stop(30.0);
    killed.insert(killed.end(), rk.begin(), rk.end());
    for (const auto& c : recorder.children())
      // 6: it recorded to the end, with losses it wrote into the file (checked below).
      if (recording_stopped.empty() && c.exited && !(WIFEXITED(c.status) && (WEXITSTATUS(c.status) == 0 || WEXITSTATUS(c.status) == 6)))
        recording_stopped = "flight-recorder " + describe_exit(c.status);
    if (!recording_stopped.empty() && !recorder.children().empty())
      std::fprintf(stderr, "flight-sitl: %s; its log ends:\n%s", recording_stopped.c_str(),
                   tail_of(recorder.children().back().log_path, 8).c_str());
  }
  close_readers();
  for (const auto& k : killed) std::fprintf(stderr, "flight-sitl: %s did not stop on SIGTERM and was killed\n", k.c_str());

  int64_t mission_t0 = 0;
  const std::vector<Sample> samples = join_samples(truth, refs, estimates, mission_t0);
  std::vector<PhaseInfo> info;
  static const char* type_names[] = {"takeoff", "hover", "goto", "waypoints", "land", "circle"};
  for (const auto& it : mission.items()) info.push_back({it.name, type_names[static_cast<int>(it.type)]});
  const auto phases = phase_metrics(samples, info);

  const double sim_s = truth.size() > 1 ? static_cast<double>(truth.back().stamp_ns - truth.front().stamp_ns) * 1e-9 : 0.0;
  const double wall_s = static_cast<double>(last_truth_wall - first_truth_wall) * 1e-9;
  const double ratio = wall_s > 0 ? sim_s / wall_s : 0.0;

  std::printf("\n%-10s %-10s %8s %9s %9s %10s %9s %13s %15s\n", "phase", "type", "time (s)", "rms (cm)", "max (cm)",
              "overshoot", "settling", "est rms (cm)", "effort (rad/s)");
  nlohmann::json j_phases = nlohmann::json::object();
  for (const auto& p : phases) {
    j_phases[p.name] = to_json(p);
    if (p.samples == 0) {
      // Not flown (a flight that ended before it): no figures, rather than zeros that read as perfect.
      std::printf("%-10s %-10s %8s   not flown\n", p.name.c_str(), p.type.c_str(), "-");
      continue;
    }
    std::printf("%-10s %-10s %8.1f %9.2f %9.2f", p.name.c_str(), p.type.c_str(), p.end_s - p.start_s, p.rms_m * 100, p.max_m * 100);
    if (p.is_step) std::printf(" %9.1f%% %8.2fs", p.overshoot_pct, p.settling_s);
    else std::printf(" %10s %9s", "", "");
    std::printf(" %13.2f %15.1f%s", p.estimate_rms_m * 100, p.effort_rms_radps,
                p.is_step && !p.settled ? "  (not settled)" : "");
    std::printf("\n");
  }
  std::printf("\n%.1f s simulated in %.1f s wall: %.2fx real time\n", sim_s, wall_s, ratio);
  nlohmann::json loop = nlohmann::json::object();
  if (have_status) {
    // flightd's own view of its loop (ControllerStatus): in real time, how late it woke.
    const auto& w = status.wake_latency();
    const auto& c = status.cycle_time();
    const auto& e2e = status.sensor_to_actuator();
    std::printf("flightd: %llu cycles, %llu overruns, %llu trigger timeouts; wake-up latency p50 %.0f us, p99 %.0f us, max %.0f us; "
                "cycle p99 %.0f us; sensor to actuator p50 %.0f us, p99 %.0f us\n",
                static_cast<unsigned long long>(status.cycles()), static_cast<unsigned long long>(status.overruns()),
                static_cast<unsigned long long>(status.trigger_timeouts()), w.p50_us(), w.p99_us(), w.max_us(), c.p99_us(),
                e2e.p50_us(), e2e.p99_us());
    loop = {{"cycles", status.cycles()}, {"overruns", status.overruns()}, {"wake_p50_us", w.p50_us()},
            {"wake_p99_us", w.p99_us()}, {"wake_max_us", w.max_us()}, {"cycle_p99_us", c.p99_us()},
            {"estimate_rejected", status.estimate_rejected()}, {"plugin_errors", status.plugin_errors()},
            {"trigger_timeouts", status.trigger_timeouts()}, {"sensor_to_actuator_p50_us", e2e.p50_us()},
            {"sensor_to_actuator_p99_us", e2e.p99_us()}};
  }
  // Every swap, with what flightd measured and what the truth says: the tracking error of the
  // true position in the 3 s after the switch above its level in the 1 s before, and how much
  // height was lost against the reference over the same windows.
  nlohmann::json swaps = nlohmann::json::array();
  if (!swap_reports.empty()) std::printf("\n%-24s %-24s %-44s %8s %9s %9s %7s\n", "swap from", "to", "result", "step", "dev (cm)", "true (cm)", "missed");
  for (const auto& w : swap_reports) {
    const double ts = w.swap_time_ns() ? static_cast<double>(static_cast<int64_t>(w.swap_time_ns()) - mission_t0) * 1e-9 : -1.0;
    double before = 0, after = 0, z_before = 0, z_after = 0;
    for (const auto& smp : samples) {
      if (ts < 0) break;
      double e2 = 0;
      for (int k = 0; k < 3; ++k) e2 += (smp.position[k] - smp.reference[k]) * (smp.position[k] - smp.reference[k]);
      const double e = std::sqrt(e2), low = smp.reference[2] - smp.position[2];
      if (smp.t_s >= ts - 1.0 && smp.t_s < ts) {
        before = std::max(before, e);
        z_before = std::max(z_before, low);
      } else if (smp.t_s >= ts && smp.t_s < ts + 3.0) {
        after = std::max(after, e);
        z_after = std::max(z_after, low);
      }
    }
    const std::string result(w.swap_result().data());
    nlohmann::json e = {{"from", std::string(w.swap_from().data())},
                        {"to", std::string(w.swap_to().data())},
                        {"result", result},
                        {"time_s", ts},
                        {"output_step", w.swap_output_step()},
                        {"deviation_m", w.swap_deviation_m()},
                        {"true_deviation_m", std::max(0.0, after - before)},
                        {"altitude_loss_m", std::max(0.0, z_after - z_before)},
                        {"missed_cycles", w.swap_missed_cycles()}};
    std::printf("%-24s %-24s %-44.44s %8.4f %9.2f %9.2f %7llu\n", w.swap_from().data(), w.swap_to().data(), result.c_str(),
                w.swap_output_step(), w.swap_deviation_m() * 100, e["true_deviation_m"].get<double>() * 100,
                static_cast<unsigned long long>(w.swap_missed_cycles()));
    swaps.push_back(e);
  }
  // flightd's events, each once, from its log ("event at T s: text"; T in loop time).
  nlohmann::json events = read_flightd_events((fs::path(run_dir) / "flightd.log").string(), mission_t0);
  // Each restarted flightd's events after the first one's; and what each restart cost: the
  // height lost from the end of the old flightd until the new one had held the vehicle 1.5 s.
  nlohmann::json j_restarts = nlohmann::json::array();
  for (const auto& r : restarts) {
    const nlohmann::json later = read_flightd_events(r.log, mission_t0);
    events.insert(events.end(), later.begin(), later.end());
    double took_over_s = -1.0;
    for (const auto& e : later)
      if (e["text"].get<std::string>().rfind("fallback: resumed", 0) == 0) {
        took_over_s = e["t_s"].get<double>() - static_cast<double>(r.exit_stamp_ns - mission_t0) * 1e-9;
        break;
      }
    const int64_t until = took_over_s < 0 ? std::numeric_limits<int64_t>::max() : r.exit_stamp_ns + static_cast<int64_t>((took_over_s + 1.5) * 1e9);
    double lowest = r.z_m;
    for (const auto& t : truth)
      if (t.stamp_ns >= r.exit_stamp_ns && t.stamp_ns <= until) lowest = std::min(lowest, t.p[2]);
    j_restarts.push_back({{"exit", r.exit}, {"t_s", static_cast<double>(r.exit_stamp_ns - mission_t0) * 1e-9}, {"z_m", r.z_m},
                          {"took_over_after_s", took_over_s}, {"height_lost_m", r.z_m - lowest}, {"log", r.log}});
    std::printf("flightd restart: %s at z = %.2f m; the new flightd %s; %.3f m lost\n", r.exit.c_str(), r.z_m,
                took_over_s < 0 ? "did not take over" : ("took over after " + std::to_string(took_over_s) + " s").c_str(),
                r.z_m - lowest);
  }
  if (!events.empty()) {
    std::printf("\nflightd events:\n");
    for (const auto& e : events) std::printf("  %8.2f s  %s\n", e["t_s"].get<double>(), e["text"].get<std::string>().c_str());
  }
  nlohmann::json ground = nlohmann::json::object();
  if (follow && !truth.empty()) {
    ground = ground_report(truth, events, station, mission_t0);
    ground["duration_reached"] = duration_reached;
    std::printf("ground station at %.1f %.1f %.1f: distance at setpoint loss %.2f m, max %.2f m, final %.2f m\n", station[0],
                station[1], station[2], ground["distance_at_setpoint_loss_m"].get<double>(),
                ground["max_distance_m"].get<double>(), ground["final_distance_m"].get<double>());
  }
  // A mission flown to the end whose truth stops early (a starved or unmatched reader) would be
  // judged on part of the flight: a phase without a single truth sample fails it.
  if (failure.empty() && complete)
    for (const auto& p : phases)
      if (p.samples == 0) {
        failure = "no plant truth during phase '" + p.name + "' (the truth stream stopped at " +
                  std::to_string(sim_s) + " s): the figures would be incomplete";
        break;
      }
  // The recording must hold the whole flight, or the result says it does not.
  nlohmann::json recording = nlohmann::json::object();
  if (!record_path.empty()) {
    RecordingExpectation ex;
    ex.path = record_path;
    ex.recorder_failure = recording_stopped;
    // From the mission's start (the first step in lockstep, where the recorder is waited for) to
    // the last truth this process received.
    ex.start_ns = lockstep && !truth.empty() ? truth.front().stamp_ns : mission_t0;
    ex.end_ns = truth.empty() ? ex.start_ns : truth.back().stamp_ns;
    if (lockstep) {
      ex.counts[flight::dds::topic::scoped(ns0, topic::plant_truth)] = truth.size();
      for (const auto& w : followers) ex.counts[flight::dds::topic::scoped(w->ns, topic::plant_truth)] = w->truth.size();
    }
    const RecordingCheck rc = check_recording(ex);
    recording = rc.json;
    std::printf("recording %s: %s\n", record_path.c_str(), rc.complete ? "complete" : ("INCOMPLETE: " + rc.why).c_str());
    if (!rc.complete && failure.empty()) failure = "recording incomplete: " + rc.why;
  }
  // A formation: each vehicle's figures, and how close any two came (truth, all instants).
  nlohmann::json formation = nlohmann::json::object();
  std::vector<VehicleTrack> tracks;
  Separation sep;
  if (vehicles > 1) {
    auto figures = [&](const std::string& ns, const std::vector<TruthPoint>& tr, std::vector<RefPoint>& rf,
                       const std::map<int64_t, std::array<double, 3>>& est, bool crash, bool done) {
      int64_t t0 = 0;
      const auto smp = join_samples(tr, rf, est, t0);
      double e2 = 0, emax = 0;
      for (const auto& x : smp) {
        double d2 = 0;
        for (int k = 0; k < 3; ++k) d2 += (x.position[k] - x.reference[k]) * (x.position[k] - x.reference[k]);
        e2 += d2;
        emax = std::max(emax, std::sqrt(d2));
      }
      nlohmann::json jp = nlohmann::json::object();
      for (const auto& p : phase_metrics(smp, info)) jp[p.name] = to_json(p);
      VehicleTrack vt{ns, {}};
      for (const auto& t : tr) vt.points.push_back({static_cast<double>(t.stamp_ns - mission_t0) * 1e-9, t.p});
      tracks.push_back(std::move(vt));
      return nlohmann::json{{"name", ns},
                            {"start_m", tr.empty() ? std::array<double, 3>{} : tr.front().p},
                            {"final_position_m", tr.empty() ? std::array<double, 3>{} : tr.back().p},
                            {"crashed", crash},
                            {"mission_complete", done},
                            {"tracking_rms_m", smp.empty() ? 0.0 : std::sqrt(e2 / static_cast<double>(smp.size()))},
                            {"tracking_max_m", emax},
                            {"truth_samples", tr.size()},
                            {"phases", jp}};
    };
    nlohmann::json per = nlohmann::json::array();
    per.push_back(figures(ns0, truth, refs, estimates, crashed, complete || (have_status && status.mission_complete())));
    for (auto& w : followers)
      per.push_back(figures(w->ns, w->truth, w->refs, w->estimates, w->crashed, w->have_status && w->status.mission_complete()));
    std::vector<const std::vector<TruthPoint>*> all{&truth};
    for (auto& w : followers) all.push_back(&w->truth);
    sep = min_separation(all, safety_m);
    const double sep_t = static_cast<double>(sep.stamp_ns - mission_t0) * 1e-9;
    std::printf("\n%-8s %14s %16s %10s %10s %s\n", "vehicle", "start y (m)", "final (m)", "rms (cm)", "max (cm)", "");
    for (const auto& v : per) {
      const auto fp = v["final_position_m"];
      std::printf("%-8s %14.2f %5.2f %5.2f %5.2f %10.2f %10.2f %s\n", v["name"].get<std::string>().c_str(),
                  v["start_m"][1].get<double>(), fp[0].get<double>(), fp[1].get<double>(), fp[2].get<double>(),
                  v["tracking_rms_m"].get<double>() * 100, v["tracking_max_m"].get<double>() * 100,
                  v["crashed"].get<bool>() ? "CRASHED" : "");
    }
    const std::string pair = sep.a >= 0 ? per[sep.a]["name"].get<std::string>() + "-" + per[sep.b]["name"].get<std::string>() : "";
    std::printf("minimum separation %.3f m (%s) at t = %.2f s; under the safety distance %.2f m for %.2f s%s\n", sep.min_m,
                pair.c_str(), sep_t, safety_m, sep.below_s, sep.min_m < safety_m ? "  VIOLATION" : "");
    nlohmann::json series = nlohmann::json::array();
    std::vector<std::pair<double, double>> sep_plot;
    for (const auto& [st, d] : sep.series) {
      const double ts = static_cast<double>(st - mission_t0) * 1e-9;
      series.push_back({ts, d});
      sep_plot.emplace_back(ts, d);
    }
    formation = {{"vehicles", per},
                 {"spacing_m", spacing_m},
                 {"safety_distance_m", safety_m},
                 {"min_separation_m", sep.min_m},
                 {"min_separation_t_s", sep_t},
                 {"min_separation_pair", pair},
                 {"below_safety_s", sep.below_s},
                 {"violation", sep.min_m < safety_m},
                 {"separation_series", series}};
    const std::string ftitle = "flight-sitl: " + std::to_string(vehicles) + " vehicles, " + mission.name() + " with " + controller;
    if (auto e = write_formation_plot(plot_path, tracks, sep_plot, safety_m, ftitle); !e.empty())
      std::fprintf(stderr, "flight-sitl: %s\n", e.c_str());
  }
  // A flight that "landed and disarmed" may never have flown: a controller that keeps the rotors
  // at idle completes a mission on the ground. A mission whose reference climbs must climb.
  if (failure.empty() && !truth.empty()) {
    double ref_top = 0.0, top = 0.0;
    for (double t = 0.0; t <= mission.duration_s(); t += 0.1) ref_top = std::max(ref_top, mission.reference(t, {0, 0, 0}).position_m[2]);
    for (const auto& t : truth) top = std::max(top, t.p[2] - truth.front().p[2]);
    if (ref_top > 0.3 && top < 0.1) {
      char why[160];
      std::snprintf(why, sizeof why, "the vehicle never left the ground (at most %.3f m above its start; the mission climbs to %.2f m)",
                    top, ref_top);
      failure = why;
    }
  }
  // flightd's own controller took over from the plugin: the envelope was breached or the
  // controller failed, whatever the mission did afterwards.
  // That comes first in the result: a disarm before the mission's end, or flightd's exit after a
  // crashed plugin, follow from it.
  for (const auto& e : events) {
    const std::string text = e["text"].get<std::string>();
    if (text.rfind("fallback: ", 0) != 0) continue;
    failure = "flightd's fallback controller took over (" + text + ")" + (failure.empty() ? "" : "; then " + failure);
    break;
  }
  const bool ok = failure.empty() && (complete || (follow && duration_reached));
  std::array<double, 3> final_position{};
  double max_horizontal = 0.0;  // from where the vehicle stood at the start
  if (!truth.empty()) {
    final_position = truth.back().p;
    for (const auto& t : truth)
      max_horizontal = std::max(max_horizontal, std::hypot(t.p[0] - truth.front().p[0], t.p[1] - truth.front().p[1]));
  }
  if (ok && !complete) std::printf("result: ok (followed the ground station until --duration)\n");
  else if (ok) std::printf("result: ok (mission complete, landed and disarmed)\n");
  else std::printf("result: FAILED: %s\n", failure.empty() ? "mission not complete" : failure.c_str());

  nlohmann::json summary = {{"ok", ok},
                            {"failure", failure},
                            {"mission", mission.name()},
                            {"controller", controller},
                            {"lockstep", lockstep},
                            {"seed", seed},
                            {"mission_complete", complete},
                            {"crashed", crashed},
                            {"sim_s", sim_s},
                            {"wall_s", wall_s},
                            {"realtime_factor", ratio},
                            {"truth_samples", truth.size()},
                            {"flightd", loop},
                            {"swaps", swaps},
                            {"events", events},
                            {"flightd_restarts", j_restarts},
                            {"final_position_m", final_position},
                            {"max_horizontal_from_start_m", max_horizontal},
                            {"ground", ground},
                            {"phases", j_phases},
                            {"cpu", {{"children_s", cpu_s(ru_children)}, {"self_s", cpu_s(ru_self)}, {"vehicles", vehicles}}}};
  if (vehicles > 1) summary["formation"] = formation;
  if (!record_path.empty()) summary["recording"] = recording;
  if (!can_if.empty()) {
    summary["motors"] = {{"interface", can_if}, {"feedback_samples", fb_count},
                         {"online_mask_throughout", fb_count > 50 ? fb_online_all : 0u}, {"online_mask_last", fb_last_online},
                         {"fault_flags_seen", fb_faults},
                         {"mean_rotor_speed_radps", fb_count ? fb_speed_sum / static_cast<double>(fb_count) : 0.0}};
    std::printf("motors over %s: %llu MotorFeedback, ESCs online throughout %#x, faults seen %#x\n", can_if.c_str(),
                static_cast<unsigned long long>(fb_count), fb_count > 50 ? fb_online_all : 0u, fb_faults);
  }
  for (const auto& p : phases) summary[p.name] = to_json(p);  // hover.rms_m, step.overshoot_pct ...
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << summary.dump(2) << "\n";
    if (!f) std::fprintf(stderr, "flight-sitl: cannot write %s\n", json_path.c_str());
  }
  const std::string title = "flight-sitl: " + mission.name() + " with " + controller + (lockstep ? " (lockstep)" : " (real time)");
  if (vehicles > 1) std::printf("plot: %s\n", plot_path.c_str());  // drawn with the formation's figures above
  else if (auto e = write_flight_plot(plot_path, samples, phases, title); !e.empty()) std::fprintf(stderr, "flight-sitl: %s\n", e.c_str());
  else std::printf("plot: %s\n", plot_path.c_str());
  return ok ? 0 : 1;
}
