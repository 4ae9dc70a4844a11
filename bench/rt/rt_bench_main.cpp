// flight-bench-rt: flightd's wake-up latency side by side with cyclictest's, idle and under
// stress-ng load, in alternating short runs (cyclictest, flightd, cyclictest, flightd, ...) so that
// the host's drifting noise falls on both alike; the figure that counts is the ratio
// flightd / cyclictest per pair, and its median over pairs. Beside it: flightd's
// sensor-to-actuator latency and a bare one-hop Fast DDS ping-pong measured in the same command.
//
// flightd runs in real time with the whole simulated stack (flight-sim, flight-mocap with no
// simulated latency, flight-estimator), hovering; cyclictest runs with the same priority,
// interval and CPU, with -m, twice per pair: alone on the machine, and beside the flying stack
// (flightd's control thread then on another CPU), which is the conditions flightd itself runs in.
// Every thread of the stack but flightd's control and publisher threads runs on the other CPUs (--placement: or
// flightd's other threads on the control thread's CPU, or anywhere), as on a vehicle whose RT
// core is kept free. Each pair ends with cyclictest and the bare hop run again: how far a ratio
// moves between two runs of the same tool is the host's noise floor, printed beside flightd's.
// --soak S instead flies S seconds under load and reports overruns, RSS growth and any process
// that died.
//
// The sensor-to-actuator latency is measured three ways per pair: the timer-driven loop, the
// estimate-triggered loop, and the estimate-triggered loop with a real-time sensor path
// (--sensor-priority: flight-sim's step loop and the DDS delivery threads of flight-sim,
// flight-mocap and flight-estimator at SCHED_FIFO; flightd's stay SCHED_OTHER). Its yardstick is
// the one-way time of a bare ping-pong hop, measured alone after the flights and also during the
// estimate-triggered ones, at the same scheduling as their sensor path; the processes' own exit
// lines say how old a sample was at each stage, so a missed target names the hop.
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dds_ping.hpp"
#include "flight/rt/histogram.hpp"
#include "flight/dds/domain_lease.hpp"
#include "process_group.hpp"

namespace fs = std::filesystem;
using flight::sitl::ProcessGroup;
using nlohmann::json;

namespace {

std::atomic<bool> g_stop{false};
// DDS hops between the mocap sample's stamp (taken by flight-sim) and flightd:
// sim -> mocap -> estimator -> flightd.
constexpr int kHops = 3;
// Every controller plugin for the quadrotor; the cycle-time target holds for each.
constexpr const char* kQuadrotorPlugins[] = {"pid_cascade", "lqr", "state_feedback_observer", "lpf_pid"};
constexpr double kCycleTargetUs = 50.0;
void on_signal(int) { g_stop = true; }

// A latency distribution as (upper edge us, count) buckets; percentiles by walking them.
struct Distribution {
  std::vector<std::pair<double, uint64_t>> buckets;  // sorted by edge
  double max_us = 0.0;
  uint64_t count() const {
    uint64_t n = 0;
    for (const auto& b : buckets) n += b.second;
    return n;
  }
  double quantile(double q) const {
    const uint64_t n = count();
    if (n == 0) return 0.0;
    const auto target = static_cast<uint64_t>(std::ceil(q * static_cast<double>(n)));
    uint64_t seen = 0;
    for (const auto& [edge, c] : buckets) {
      seen += c;
      if (seen >= target) return std::min(edge, max_us);
    }
    return max_us;
  }
  json figures() const {
    return {{"p50_us", quantile(0.5)}, {"p99_us", quantile(0.99)}, {"p999_us", quantile(0.999)}, {"max_us", max_us},
            {"count", count()}};
  }
};

Distribution from_samples(std::vector<double> v) {
  Distribution d;
  std::sort(v.begin(), v.end());
  for (double x : v) {
    const double edge = std::ceil(x);
    if (d.buckets.empty() || d.buckets.back().first != edge) d.buckets.push_back({edge, 0});
    ++d.buckets.back().second;
    d.max_us = std::max(d.max_us, x);
  }
  return d;
}

Distribution from_flightd(const json& h) {
  Distribution d;
  for (const auto& b : h["buckets"]) d.buckets.push_back({b[0].get<double>(), b[1].get<uint64_t>()});
  d.max_us = h.value("max_us", 0.0);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}


// Puts a distribution into flightd's own buckets (LatencyHistogram: 16 per decade, percentiles
// read at a bucket's upper edge), so that both tools' percentiles carry the same quantisation:
// compared at 1 us against ~15 % wide buckets, flightd would look up to 15 % worse than it is.
Distribution in_flightd_buckets(const Distribution& d) {
  std::map<int, uint64_t> counts;
  for (const auto& [us, n] : d.buckets) counts[flight::rt::LatencyHistogram::bucket(us)] += n;
  Distribution out;
  out.max_us = d.max_us;
  for (const auto& [b, n] : counts) out.buckets.push_back({flight::rt::LatencyHistogram::upper_us(b), n});
  return out;
}

// cyclictest -h prints one line per microsecond: "000123 000045"; -m locks memory.
Distribution run_cyclictest(const fs::path& dir, int priority, int interval_us, int cpu, double seconds, std::string& err) {
  ProcessGroup g;
  const fs::path out = dir / "cyclictest.txt";
  err = g.spawn("cyclictest",
                {"/usr/bin/cyclictest", "-m", "-q", "-t1", "-p", std::to_string(priority), "-i", std::to_string(interval_us),
                 "-a", std::to_string(cpu), "-D", std::to_string(static_cast<int>(seconds)), "-h", "20000"},
                out.string());
  Distribution d;
  if (!err.empty()) return d;
  while (!g.poll() && !g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::istringstream in(slurp(out));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# Max Latencies:", 0) == 0) d.max_us = std::stod(line.substr(16));
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double us = 0;
    uint64_t n = 0;
    if (ls >> us >> n && n > 0) d.buckets.push_back({us, n});
  }
  if (d.buckets.empty()) err = "cyclictest printed no histogram: " + slurp(out).substr(0, 300);
  return in_flightd_buckets(d);
}

struct StackRun {
  Distribution wake, cycle, e2e, transport;
  Distribution ping_during;  // the bare one-hop ping-pong, measured while this flight ran
  Distribution cyclictest;   // StackOptions::cyclictest_beside
  // Where along the sensor path a mocap sample's age stands, from the processes' own exit lines
  // (LatencyHistogram::summary): written by flight-sim, at flight-mocap, at flight-estimator.
  std::map<std::string, json> path;
  uint64_t overruns = 0, trigger_timeouts = 0, cycles = 0;
  std::vector<long> rss_kb;
  std::string failure;
  int swaps_switched = 0, swaps_tried = 0;
};

long rss_kb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string k;
  long v = -1;
  while (f >> k)
    if (k == "VmRSS:") {
      f >> v;
      break;
    }
  return v;
}

// Where the stack's threads run, beside flightd's control thread on its CPU (taskset).
enum class Placement {
  shared,      // anywhere, the control thread's CPU included
  stack_off,   // every other thread on the other CPUs, as on a vehicle whose RT core is kept
               // for flightd's control thread and its publisher (both place themselves on rt.cpu)
  flightd_on,  // flightd's other threads (its DDS listeners) on the control thread's CPU, the
               // other processes off it: the RT core is flightd's
};
const std::map<std::string, Placement> kPlacements{
    {"shared", Placement::shared}, {"stack-off", Placement::stack_off}, {"flightd-on", Placement::flightd_on}};
const char* name(Placement p) {
  for (const auto& [k, v] : kPlacements)
    if (v == p) return k.c_str();
  return "?";
}

// What a run of the whole stack measures beside flightd's own figures.
struct StackOptions {
  std::string trigger = "timer";
  std::string plugin = "pid_cascade";
  int sensor_priority = 0;     // flight-sim, flight-mocap, flight-estimator --rt-priority (0: SCHED_OTHER)
  int ping_domain = -1;        // >= 0: a one-hop ping-pong against this pong during the window
  double rss_every_s = 0;      // > 0: sample flightd's RSS this often
  double swap_every_s = 0;     // > 0: a flightctl every this often: a swap, or a status if status_only
  bool status_only = false;
  // cyclictest's baseline under the same conditions: flightd's control thread moves to another
  // CPU and cyclictest runs on the measured one while the stack flies.
  bool cyclictest_beside = false;
  Placement placement = Placement::shared;
};

// The CPUs other than `cpu`, as taskset's list ("0" on two cores with cpu 1).
std::string other_cpus(int cpu) {
  std::string list;
  const int n = static_cast<int>(std::thread::hardware_concurrency());
  for (int c = 0; c < n; ++c)
    if (c != cpu) list += (list.empty() ? "" : ",") + std::to_string(c);
  return list.empty() ? std::to_string(cpu) : list;
}

StackRun run_stack(const fs::path& dir, const fs::path& bin, const fs::path& data, const fs::path& plugins, int domain,
                   int priority, int interval_us, int cpu, double seconds, const StackOptions& o = {}) {
  StackRun r;
  const int flightd_cpu = o.cyclictest_beside ? (cpu == 0 ? 1 : 0) : cpu;
  const std::string& trigger = o.trigger;
  const int sensor_priority = o.sensor_priority;
  const double rss_every_s = o.rss_every_s, swap_every_s = o.swap_every_s;
  fs::create_directories(dir);
  const fs::path cfg = dir / "flightd.yaml";
  std::ofstream(cfg) << "vehicle_model: " << (data / "models/quadrotor.yaml").string() << "\n"
                     << "loop_rate_hz: " << 1e6 / interval_us << "\n"
                     << "time_mode: realtime\ntrigger: " << trigger << "\nrt: {priority: " << priority << ", cpu: " << flightd_cpu << ", lock_memory: true}\n"
                     << "plugin: {name: " << o.plugin << ", dir: " << plugins.string() << "}\n"
                     << "mission: {file: " << (data / "missions/hover_long.yaml").string() << ", autostart: true}\n"
                     << "dds: {domain_id: " << domain << "}\n"
                     // Short enough that a swap every second is possible (one swap at a time);
                     // the same in runs with and without swaps.
                     << "swap: {shadow_s: 0.2, blend_s: 0.1, window_s: 0.5}\n";
  const std::string dom = std::to_string(domain);
  const std::string rate = std::to_string(1e6 / interval_us);
  // The sensor path: flight-sim's step loop (the simulated hardware) and the DDS threads of the
  // three processes a mocap sample passes before flightd. flightd's own DDS threads stay
  // SCHED_OTHER whatever this is.
  const std::string sensor_rt = std::to_string(sensor_priority);
  ProcessGroup g;
  std::string err;
  // flightd's control thread pins itself to its CPU (rt.cpu) whatever mask it inherits.
  auto placed = [&](std::vector<std::string> argv, bool is_flightd = false) {
    std::string cpus;
    if (o.placement == Placement::stack_off) cpus = other_cpus(cpu);
    // With cyclictest beside, its CPU keeps flightd's other threads and cyclictest stands in for
    // the control thread, which has moved away.
    if (o.placement == Placement::flightd_on) cpus = is_flightd ? std::to_string(cpu) : other_cpus(cpu);
    if (!cpus.empty()) argv.insert(argv.begin(), {"/usr/bin/taskset", "-c", cpus});
    return argv;
  };
  err += g.spawn("flight-sim", placed({(bin / "flight-sim").string(), "--model", (data / "models/quadrotor.yaml").string(),
                                "--step-rate", rate, "--physics-rate", std::to_string(2e6 / interval_us), "--domain", dom,
                                "--rt-priority", sensor_rt}),
                 (dir / "sim.log").string());
  err += g.spawn("flight-mocap", placed({(bin / "flight-mocap").string(), "--latency", "0", "--domain", dom, "--rt-priority", sensor_rt}),
                 (dir / "mocap.log").string());
  err += g.spawn("flight-estimator", placed({(bin / "flight-estimator").string(), "--domain", dom, "--rt-priority", sensor_rt}),
                 (dir / "estimator.log").string());
  err += g.spawn("flightd", placed({(bin / "flightd").string(), "--config", cfg.string()}, true), (dir / "flightd.log").string());
  if (!err.empty()) {
    r.failure = err;
    return r;
  }
  auto ctl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {(bin / "flightctl").string(), "--domain", dom, "--json"});
    ProcessGroup c;
    c.spawn("flightctl", args, (dir / "ctl.json").string());
    while (!c.poll()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return json::parse(slurp(dir / "ctl.json"), nullptr, false);
  };
  // Take off and settle, then start the measuring window.
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const pid_t fd_pid = g.children()[3].pid;
  const json at_reset = ctl({"stats", "--reset"});
  if (at_reset.is_discarded()) r.failure = "flightd did not answer flightctl stats";
  // The cycle counter is not reset with the histograms: the window's cycles are the difference.
  const uint64_t cycles_at_reset = at_reset.is_discarded() ? 0 : at_reset.value("cycles", 0ULL);
  const auto t0 = std::chrono::steady_clock::now();
  // The one-hop yardstick under the same conditions as the flight's own hops: a ping-pong
  // between this process and the pong while the stack flies, at the sensor path's scheduling.
  flight::bench::PingResult ping;
  std::thread pinger;
  if (o.ping_domain >= 0)
    pinger = std::thread([&] { ping = flight::bench::run_ping(o.ping_domain, std::max(1.0, seconds - 1.5), 500.0, sensor_priority); });
  if (o.cyclictest_beside) {
    std::string cerr_text;
    r.cyclictest = run_cyclictest(dir, priority, interval_us, cpu, seconds, cerr_text);
    if (!cerr_text.empty()) r.failure = "cyclictest beside the stack: " + cerr_text;
  }
  double next_rss = 0.0, next_swap = swap_every_s;
  // Swaps back and forth between two controllers, one flightctl at a time, each started on the
  // second; flightctl's own DDS start-up runs beside the loop, as an operator's would.
  ProcessGroup swapper;
  bool swapping = false;
  while (r.failure.empty() && !g_stop.load()) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t >= seconds) break;
    if (swapping) {
      if (const auto* c = swapper.poll()) {
        swapping = false;
        r.swaps_switched += WIFEXITED(c->status) && WEXITSTATUS(c->status) == 0;
      }
    }
    if (swap_every_s > 0 && !swapping && t >= next_swap) {
      // The control condition starts the same flightctl, which asks for the status instead: what
      // an operator's tool costs the loop without any swap.
      if (o.status_only)
        swapper.spawn("flightctl", {(bin / "flightctl").string(), "--domain", dom, "status"}, (dir / "swap.log").string());
      else
        swapper.spawn("flightctl", {(bin / "flightctl").string(), "--domain", dom, "swap", r.swaps_tried % 2 ? "pid_cascade" : "lqr"},
                      (dir / "swap.log").string());
      swapping = true;
      ++r.swaps_tried;
      next_swap += swap_every_s;
    }
    if (rss_every_s > 0 && t >= next_rss) {
      r.rss_kb.push_back(rss_kb(fd_pid));
      next_rss += rss_every_s;
    }
    if (const auto* c = g.poll()) r.failure = c->name + " " + flight::sitl::describe_exit(c->status);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (pinger.joinable()) pinger.join();
  r.ping_during = in_flightd_buckets(from_samples(ping.one_way_us));
  if (r.failure.empty()) {
    const json s = ctl({"stats"});
    if (s.is_discarded() || !s.contains("histograms")) {
      r.failure = "no statistics from flightd";
    } else {
      r.wake = from_flightd(s["histograms"]["wake_latency"]);
      r.cycle = from_flightd(s["histograms"]["cycle_time"]);
      r.e2e = from_flightd(s["histograms"]["sensor_to_actuator"]);
      r.transport = from_flightd(s["histograms"]["mocap_transport"]);
      r.overruns = s.value("overruns", 0ULL);
      r.trigger_timeouts = s.value("trigger_timeouts", 0ULL);
      r.cycles = s.value("cycles", 0ULL) - cycles_at_reset;
    }
  }
  g.stop();
  for (const auto& [key, log] : {std::pair<std::string, std::string>{"sim_written", "sim.log"},
                                 {"at_mocap", "mocap.log"},
                                 {"at_estimator", "estimator.log"}}) {
    std::istringstream in(slurp(dir / log));
    std::string line;
    while (std::getline(in, line)) {
      const auto at = line.find("sensor path: ");
      const auto q = line.find("p50 ", at == std::string::npos ? 0 : at);
      double p50 = 0, p99 = 0, p999 = 0, mx = 0;
      if (at != std::string::npos && q != std::string::npos &&
          std::sscanf(line.c_str() + q, "p50 %lf / p99 %lf / p99.9 %lf / max %lf", &p50, &p99, &p999, &mx) == 4)
        r.path[key] = {{"p50_us", p50}, {"p99_us", p99}, {"p999_us", p999}, {"max_us", mx}};
    }
  }
  return r;
}


double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// One distribution, or the sum of one counter, over a condition's runs of one kind.
std::vector<Distribution> each(const std::vector<StackRun>& runs, Distribution StackRun::*field) {
  std::vector<Distribution> v;
  for (const auto& r : runs) v.push_back(r.*field);
  return v;
}
uint64_t total(const std::vector<StackRun>& runs, uint64_t StackRun::*field) {
  uint64_t n = 0;
  for (const auto& r : runs) n += r.*field;
  return n;
}

// Per-figure median over runs of the sensor path's stages (StackRun::path).
json median_path(const std::vector<StackRun>& runs) {
  json j;
  for (const char* stage : {"sim_written", "at_mocap", "at_estimator"})
    for (const char* k : {"p50_us", "p99_us", "p999_us", "max_us"}) {
      std::vector<double> v;
      for (const auto& r : runs)
        if (auto it = r.path.find(stage); it != r.path.end()) v.push_back(it->second[k].get<double>());
      if (!v.empty()) j[stage][k] = median(v);
    }
  return j;
}

// Per-figure median over runs.
json median_figures(const std::vector<Distribution>& runs) {
  json j;
  for (const char* k : {"p50_us", "p99_us", "p999_us", "max_us"}) {
    std::vector<double> v;
    for (const auto& d : runs) v.push_back(d.figures()[k].get<double>());
    j[k] = median(v);
  }
  return j;
}

void write_plot(const fs::path& path, const std::map<std::string, std::vector<Distribution>>& series) {
  // Wake-up latency as the fraction of wake-ups later than x (complementary CDF) on log-log axes,
  // one curve per tool and condition, all pairs merged: unlike per-bucket counts it does not
  // depend on the bucket widths (1 us in cyclictest, logarithmic in flightd) and it shows the tail.
  const double W = 900, H = 480, x0 = 70, y0 = 40, pw = 780, ph = 380;
  std::ofstream f(path);
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='" << x0 << "' y='24' font-size='14'>wake-up latency: flightd vs cyclictest (same priority, interval, CPU)</text>\n"
    << "<rect x='" << x0 << "' y='" << y0 << "' width='" << pw << "' height='" << ph << "' fill='none' stroke='#444'/>\n";
  auto px = [&](double us) { return x0 + (std::log10(std::max(us, 1.0)) / 5.0) * pw; };  // 1 us .. 100 ms
  auto py = [&](double frac) { return y0 + ph - (std::log10(std::max(frac, 1e-7)) + 7.0) / 7.0 * ph; };
  for (int d = 0; d <= 5; ++d)
    f << "<text x='" << px(std::pow(10, d)) << "' y='" << y0 + ph + 16 << "' font-size='10' text-anchor='middle'>1e" << d
      << " us</text>\n";
  for (int e = -7; e <= 0; ++e)
    f << "<text x='" << x0 - 6 << "' y='" << py(std::pow(10, e)) + 3 << "' font-size='10' text-anchor='end'>1e" << e << "</text>\n";
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  int i = 0;
  for (const auto& [name, runs] : series) {
    std::map<double, uint64_t> merged;
    uint64_t total = 0;
    for (const auto& r : runs)
      for (const auto& [edge, c] : r.buckets) {
        merged[edge] += c;
        total += c;
      }
    if (total == 0) continue;
    f << "<polyline fill='none' stroke='" << colors[i % 6] << "' stroke-width='1.5' points='";
    uint64_t above = total;
    for (const auto& [edge, c] : merged) {
      above -= c;
      if (above == 0) break;
      f << px(edge) << ',' << py(static_cast<double>(above) / static_cast<double>(total)) << ' ';
    }
    f << "'/>\n<text x='" << x0 + pw - 260 << "' y='" << y0 + 18 + 16 * i << "' font-size='12' fill='" << colors[i % 6] << "'>"
      << name << "</text>\n";
    ++i;
  }
  f << "<text x='" << x0 + pw / 2 << "' y='" << H - 8 << "' font-size='11' text-anchor='middle'>wake-up latency x; y: fraction of wake-ups later than x</text>\n</svg>\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-bench-rt: flightd's loop jitter against cyclictest, idle and under load"};
  int pairs = 5, priority = 80, interval_us = 2000, cpu = 1, pong_domain = -1, pong_priority = 0, sensor_priority = 70;
  double seconds = 10, soak_s = 0;
  std::string json_path, plot_path = "rt-bench.svg", run_dir;
  bool idle_only = false;
  std::string trigger = "both";
  app.add_option("--pairs", pairs, "alternating cyclictest/flightd pairs per condition")->capture_default_str();
  app.add_option("--seconds", seconds, "length of each run, s")->capture_default_str();
  app.add_option("--priority", priority, "SCHED_FIFO priority of both")->capture_default_str();
  app.add_option("--interval-us", interval_us, "loop interval of both, us")->capture_default_str();
  app.add_option("--cpu", cpu, "CPU both are pinned to")->capture_default_str();
  app.add_option("--json", json_path, "write the results as JSON");
  app.add_option("--plot", plot_path, "SVG of the wake-up latency histograms")->capture_default_str();
  app.add_option("--run-dir", run_dir, "logs (default: a new folder under /tmp)");
  app.add_flag("--idle-only", idle_only, "skip the runs under load");
  app.add_option("--trigger", trigger, "both: each pair adds a flight with trigger: estimate for the sensor-to-actuator latency; timer: not")
      ->check(CLI::IsMember({"timer", "both"}))
      ->capture_default_str();
  app.add_option("--soak", soak_s, "instead: fly this long under load and report overruns, RSS growth, deaths, s");
  app.add_option("--sensor-priority", sensor_priority,
                 "with --trigger both: each pair adds an estimate-triggered flight whose sensor path (flight-sim's step "
                 "loop, the DDS threads of flight-sim, flight-mocap and flight-estimator) runs SCHED_FIFO at this "
                 "priority, and a ping-pong with both ends so; 0: not")
      ->check(CLI::Range(0, 98))
      ->capture_default_str();
  std::string placement_name = "stack-off";
  app.add_option("--placement", placement_name,
                 "where the stack's threads run beside flightd's control thread: stack-off (every other thread on the "
                 "other CPUs), flightd-on (flightd's other threads on the control thread's CPU, the other processes "
                 "off it), shared (anywhere)")
      ->check(CLI::IsMember({"stack-off", "flightd-on", "shared"}))
      ->capture_default_str();
  app.add_option("--pong", pong_domain, "internal: run the DDS pong on this domain");
  app.add_option("--pong-priority", pong_priority, "internal: the pong's delivery threads' SCHED_FIFO priority");
  int pong_stage = 0, pong_hops = 1;
  app.add_option("--pong-stage", pong_stage, "internal: this pong's place in a chain (0: first)");
  app.add_option("--pong-hops", pong_hops, "internal: the chain's length in hops");
  double swap_every_s = 0;
  app.add_option("--swap-every", swap_every_s,
                 "instead: take turns of runs without swaps, with a flightctl status and with a controller swap every this many s, and compare");
  CLI11_PARSE(app, argc, argv);
  const Placement placement = kPlacements.at(placement_name);
  if (pong_domain >= 0) return flight::bench::run_pong(pong_domain, pong_priority, pong_stage, pong_hops);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  const fs::path bin = self, data = fs::weakly_canonical(self / "../../deploy"), plugins = fs::weakly_canonical(self / "../plugins");
  if (run_dir.empty()) run_dir = "/tmp/flight-bench-rt-" + std::to_string(getpid());
  fs::create_directories(run_dir);
  flight::dds::DomainLease lease(10, 39), pong_lease(10, 39), pong_rt_lease(10, 39), chain_lease(10, 39);
  const int domain = lease.domain();
  if (domain < 0 || pong_lease.domain() < 0 || pong_rt_lease.domain() < 0 || chain_lease.domain() < 0) {
    std::cerr << "flight-bench-rt: no free DDS domain id in 10..39\n";
    return 4;
  }
  if (!fs::exists("/usr/bin/cyclictest") || !fs::exists("/usr/bin/stress-ng")) {
    std::cerr << "flight-bench-rt: needs cyclictest (rt-tests) and stress-ng: run deploy/install-deps.sh\n";
    return 2;
  }
  auto start_load = [&](ProcessGroup& g) {
    // CPU, memory and I/O stressors, one of each per core: the RT thread must keep its deadlines.
    return g.spawn("stress-ng", {"/usr/bin/stress-ng", "--cpu", "2", "--vm", "1", "--vm-bytes", "128M", "--io", "1",
                                 "--timeout", "3600s", "--quiet"},
                   (fs::path(run_dir) / "stress.log").string());
  };

  if (soak_s > 0) {
    ProcessGroup load;
    if (auto e = start_load(load); !e.empty()) std::cerr << e << "\n";
    std::printf("soak: %.0f s under load ...\n", soak_s);
    std::fflush(stdout);
    StackOptions soak;
    soak.placement = placement;
    soak.rss_every_s = 10.0;
    const auto r = run_stack(fs::path(run_dir) / "soak", bin, data, plugins, domain, priority, interval_us, cpu, soak_s, soak);
    load.stop();
    const long warm = r.rss_kb.size() > 3 ? r.rss_kb[3] : (r.rss_kb.empty() ? 0 : r.rss_kb.front());
    const long last = r.rss_kb.empty() ? 0 : r.rss_kb.back();
    std::printf("soak: %s; overruns %llu; wake p99 %.0f us, max %.0f us; RSS %ld kB after warm-up, %ld kB at the end (%+ld kB)\n",
                r.failure.empty() ? "no process died" : r.failure.c_str(), static_cast<unsigned long long>(r.overruns),
                r.wake.quantile(0.99), r.wake.max_us, warm, last, last - warm);
    if (!json_path.empty())
      std::ofstream(json_path) << json{{"soak_s", soak_s}, {"failure", r.failure}, {"overruns", r.overruns},
                                       {"rss_kb", r.rss_kb}, {"rss_growth_kb", last - warm}, {"wake", r.wake.figures()}}.dump(2);
    return r.failure.empty() && last - warm < 1024 ? 0 : 1;
  }

  if (swap_every_s > 0) {
    // Does a hot-swap show in the loop's tail? Three conditions take turns, so that slow drifts
    // of a shared machine hit all alike: no swaps; a flightctl status every swap_every_s (the
    // control: an operator's tool starting, discovering and asking, without a swap); a swap every
    // swap_every_s. The no-swap runs' own spread is the yardstick.
    std::vector<StackRun> base, control, swap;
    static const char* kCondition[] = {"no swap", "flightctl", "swaps"};
    for (int p = 0; p < pairs && !g_stop.load(); ++p) {
      for (int with = 0; with < 3; ++with) {
        const fs::path dir = fs::path(run_dir) / (std::string(with == 0 ? "base-" : with == 1 ? "control-" : "swap-") + std::to_string(p));
        StackOptions o;
        o.placement = placement;
        o.swap_every_s = with ? swap_every_s : 0;
        o.status_only = with == 1;
        const StackRun r = run_stack(dir, bin, data, plugins, domain, priority, interval_us, cpu, seconds, o);
        if (!r.failure.empty()) {
          std::cerr << "run failed: " << r.failure << "\n";
          return 1;
        }
        std::printf("round %d %-9s wake p99 %6.0f us p99.9 %6.0f us max %6.0f us | cycle p99 %4.0f p99.9 %5.0f us max %5.0f us | overruns %llu",
                    p + 1, kCondition[with], r.wake.quantile(0.99), r.wake.quantile(0.999), r.wake.max_us, r.cycle.quantile(0.99),
                    r.cycle.quantile(0.999), r.cycle.max_us, static_cast<unsigned long long>(r.overruns));
        if (with == 2) std::printf(" | swaps %d/%d switched", r.swaps_switched, r.swaps_tried);
        std::printf("\n");
        std::fflush(stdout);
        (with == 0 ? base : with == 1 ? control : swap).push_back(r);
      }
    }
    auto figure = [](const StackRun& r, const std::string& what) {
      if (what == "overruns") return static_cast<double>(r.overruns);
      const Distribution& d = what.rfind("wake", 0) == 0 ? r.wake : r.cycle;
      const std::string q = what.substr(what.find('_') + 1);
      return q == "max" ? d.max_us : d.quantile(q == "p50" ? 0.5 : q == "p99" ? 0.99 : 0.999);
    };
    json out = {{"rounds", pairs}, {"seconds", seconds}, {"interval_us", interval_us}, {"swap_every_s", swap_every_s}};
    std::printf("\n%-12s %14s %22s %15s %12s  %s\n", "(us)", "no swap (med)", "no swap (min..max)", "flightctl (med)",
                "swaps (med)", "swaps within the no-swap spread");
    bool all_within = true;
    for (const std::string what : {"wake_p50", "wake_p99", "wake_p999", "wake_max", "cycle_p50", "cycle_p99", "cycle_p999", "cycle_max", "overruns"}) {
      std::vector<double> b, c, w;
      for (const auto& r : base) b.push_back(figure(r, what));
      for (const auto& r : control) c.push_back(figure(r, what));
      for (const auto& r : swap) w.push_back(figure(r, what));
      const double lo = *std::min_element(b.begin(), b.end()), hi = *std::max_element(b.begin(), b.end());
      const bool within = median(w) <= hi;
      // The tail is what the issue judges; the median is shown for context.
      if (what.find("p999") != std::string::npos || what.find("max") != std::string::npos) all_within = all_within && within;
      std::printf("%-12s %14.1f %10.1f .. %9.1f %15.1f %12.1f  %s\n", what.c_str(), median(b), lo, hi, median(c), median(w),
                  within ? "yes" : "NO");
      out["no_swap"][what] = {{"median", median(b)}, {"min", lo}, {"max", hi}};
      out["flightctl_only"][what] = {{"median", median(c)}, {"runs", c}};
      out["swaps"][what] = {{"median", median(w)}, {"runs", w}};
    }
    int switched = 0, tried = 0;
    for (const auto& r : swap) {
      switched += r.swaps_switched;
      tried += r.swaps_tried;
    }
    std::printf("\nswaps: %d of %d switched; tail within the no-swap spread: %s\n", switched, tried, all_within ? "yes" : "no");
    out["swaps_switched"] = switched;
    out["swaps_tried"] = tried;
    out["tail_within_spread"] = all_within;
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
    return 0;
  }

  // The pong lives for the whole benchmark; the ping runs once per pair and condition.
  ProcessGroup pong;
  const int pong_dom = pong_lease.domain();
  pong.spawn("pong", {(self / "flight-bench-rt").string(), "--pong", std::to_string(pong_dom)}, (fs::path(run_dir) / "pong.log").string());
  // The same hop with both ends' threads at the sensor path's priority: the fair yardstick for
  // the real-time sensor path, beside the bare one the target is defined on.
  const bool sensor_rt_runs = trigger == "both" && sensor_priority > 0;
  const int pong_rt_dom = pong_rt_lease.domain();
  if (sensor_rt_runs)
    pong.spawn("pong-rt",
               {(self / "flight-bench-rt").string(), "--pong", std::to_string(pong_rt_dom), "--pong-priority",
                std::to_string(sensor_priority)},
               (fs::path(run_dir) / "pong-rt.log").string());

  // A bare chain of as many hops as the sensor path, nothing but DDS in it: what any stack with
  // these hops would get from the transport alone on this machine.
  const int chain_dom = chain_lease.domain();
  for (int k = 0; k < kHops; ++k)
    pong.spawn("chain-" + std::to_string(k),
               {(self / "flight-bench-rt").string(), "--pong", std::to_string(chain_dom), "--pong-stage", std::to_string(k),
                "--pong-hops", std::to_string(kHops)},
               (fs::path(run_dir) / ("chain-" + std::to_string(k) + ".log")).string());

  json out = {{"pairs", pairs}, {"seconds", seconds}, {"interval_us", interval_us}, {"priority", priority}, {"cpu", cpu},
              {"placement", name(placement)}};
  std::map<std::string, std::vector<Distribution>> plot;
  int failures = 0;
  for (const std::string cond : {"idle", "load"}) {
    if (cond == "load" && idle_only) continue;
    ProcessGroup load;
    if (cond == "load") {
      if (auto e = start_load(load); !e.empty()) std::cerr << e << "\n";
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
    std::vector<Distribution> cyc, fd, e2e, transport, cycle, ping, ping_rt, half_rtt, chain, cyc_beside;
    std::vector<StackRun> est_runs, rt_runs;  // the estimate-triggered flights, without and with the RT sensor path
    std::map<std::string, std::vector<double>> ratios, ratios_beside, ratios_again, ratios_hop_again;
    uint64_t overruns = 0;
    for (int p = 0; p < pairs && !g_stop.load(); ++p) {
      std::string err;
      const fs::path dir = fs::path(run_dir) / (cond + "-" + std::to_string(p));
      fs::create_directories(dir);
      const Distribution c = run_cyclictest(dir, priority, interval_us, cpu, seconds, err);
      if (!err.empty()) {
        std::cerr << "cyclictest: " << err << "\n";
        ++failures;
        continue;
      }
      // The pair's first bare hop, for the hop's own repeatability (its second comes at the end).
      const Distribution first_hop = in_flightd_buckets(from_samples(flight::bench::run_ping(pong_dom, 3.0, 500.0).one_way_us));
      StackOptions beside, timer;
      beside.cyclictest_beside = true;
      beside.placement = timer.placement = placement;
      const StackRun b = run_stack(dir / "cyclictest-beside", bin, data, plugins, domain, priority, interval_us, cpu, seconds, beside);
      if (!b.failure.empty()) {
        std::cerr << "cyclictest beside the stack: " << b.failure << "\n";
        ++failures;
        continue;
      }
      const StackRun s = run_stack(dir, bin, data, plugins, domain, priority, interval_us, cpu, seconds, timer);
      if (!s.failure.empty()) {
        std::cerr << "flightd run: " << s.failure << "\n";
        ++failures;
        continue;
      }
      // One estimate-triggered flight of this pair, with the ping against ping_dom beside it;
      // false (and counted) if it failed.
      auto estimate_flight = [&](const char* sub, int sensor_prio, int ping_dom, StackRun& t) {
        StackOptions o;
        o.placement = placement;
        o.trigger = "estimate";
        o.sensor_priority = sensor_prio;
        o.ping_domain = ping_dom;
        t = run_stack(dir / sub, bin, data, plugins, domain, priority, interval_us, cpu, seconds, o);
        if (t.failure.empty()) return true;
        std::cerr << "flightd run (" << sub << "): " << t.failure << "\n";
        ++failures;
        return false;
      };
      if (trigger == "both") {
        StackRun t;
        if (!estimate_flight("estimate", 0, pong_dom, t)) continue;
        est_runs.push_back(t);
        std::printf("%-4s pair %d: sensor to actuator p99 %7.0f us (timer), %7.0f us (estimate; %llu trigger timeouts, %llu overruns)\n",
                    cond.c_str(), p + 1, s.e2e.quantile(0.99), t.e2e.quantile(0.99),
                    static_cast<unsigned long long>(t.trigger_timeouts), static_cast<unsigned long long>(t.overruns));
      }
      if (sensor_rt_runs) {
        StackRun t;
        if (!estimate_flight("estimate-rt", sensor_priority, pong_rt_dom, t)) continue;
        rt_runs.push_back(t);
        ping_rt.push_back(in_flightd_buckets(from_samples(flight::bench::run_ping(pong_rt_dom, 3.0, 500.0, sensor_priority).one_way_us)));
        std::printf("%-4s pair %d: sensor to actuator p99 %7.0f us (estimate, sensor path SCHED_FIFO %d; mocap->flightd %0.f us)\n",
                    cond.c_str(), p + 1, t.e2e.quantile(0.99), sensor_priority, t.transport.quantile(0.99));
      }
      // The control of the comparison: the same cyclictest again and the same ping again, at the
      // pair's end. Their ratio to the pair's first runs is what the host's drift alone makes of
      // a ratio, the noise floor against which flightd's ratios and the targets can be read.
      const Distribution c_again = run_cyclictest(dir, priority, interval_us, cpu, seconds, err);
      if (!err.empty()) {
        std::cerr << "cyclictest: " << err << "\n";
        ++failures;
        continue;
      }
      {
        const auto bare = flight::bench::run_ping(pong_dom, 3.0, 500.0);
        ping.push_back(in_flightd_buckets(from_samples(bare.one_way_us)));
        half_rtt.push_back(in_flightd_buckets(from_samples(bare.half_rtt_us)));
        chain.push_back(in_flightd_buckets(from_samples(flight::bench::run_ping(chain_dom, 3.0, 500.0).one_way_us)));
      }
      cyc.push_back(c);
      cyc_beside.push_back(b.cyclictest);
      fd.push_back(s.wake);
      e2e.push_back(s.e2e);
      transport.push_back(s.transport);
      cycle.push_back(s.cycle);
      overruns += s.overruns;
      const json cf = c.figures(), bf = b.cyclictest.figures(), ff = s.wake.figures(), af = c_again.figures();
      const json hf = ping.back().figures(), h1f = first_hop.figures();
      for (const char* k : {"p50_us", "p99_us", "p999_us", "max_us"}) {
        ratios[k].push_back(ff[k].get<double>() / std::max(cf[k].get<double>(), 1.0));
        ratios_beside[k].push_back(ff[k].get<double>() / std::max(bf[k].get<double>(), 1.0));
        ratios_again[k].push_back(af[k].get<double>() / std::max(cf[k].get<double>(), 1.0));
        ratios_hop_again[k].push_back(hf[k].get<double>() / std::max(h1f[k].get<double>(), 1.0));
      }
      std::printf("%-4s pair %d: cyclictest p99 %7.0f us max %7.0f us (beside the stack: %7.0f / %7.0f) | flightd p99 %7.0f us max %7.0f us, overruns %llu\n",
                  cond.c_str(), p + 1, c.quantile(0.99), c.max_us, b.cyclictest.quantile(0.99), b.cyclictest.max_us,
                  s.wake.quantile(0.99), s.wake.max_us, static_cast<unsigned long long>(s.overruns));
      std::fflush(stdout);
    }
    // The cycle time with each quadrotor plugin (the target holds for every one), a flight of
    // each, timer-driven, in the same condition.
    for (const char* plugin : kQuadrotorPlugins) {
      if (g_stop.load()) break;
      StackOptions o;
      o.placement = placement;
      o.plugin = plugin;
      const StackRun r = run_stack(fs::path(run_dir) / (cond + "-plugin-" + plugin), bin, data, plugins, domain, priority,
                                   interval_us, cpu, seconds, o);
      if (!r.failure.empty()) {
        std::cerr << "flightd run (" << plugin << "): " << r.failure << "\n";
        ++failures;
        continue;
      }
      out["cycle_time_by_plugin"][cond][plugin] = r.cycle.figures();
      out["cycle_time_by_plugin"][cond][plugin]["overruns"] = r.overruns;
      std::printf("%-4s %s: cycle time p99 %5.1f us, max %6.1f us, %llu overruns\n", cond.c_str(), plugin, r.cycle.quantile(0.99),
                  r.cycle.max_us, static_cast<unsigned long long>(r.overruns));
      std::fflush(stdout);
    }
    load.stop();
    json ratio;
    json ratio_beside;
    for (auto& [k, v] : ratios) ratio[k] = median(v);
    for (auto& [k, v] : ratios_beside) ratio_beside[k] = median(v);
    // The noise floor: per figure the median of the per-pair repeat ratios and their range.
    auto spread = [](const std::map<std::string, std::vector<double>>& rs) {
      json j;
      for (const auto& [k, v] : rs)
        if (!v.empty()) j[k] = {{"median", median(v)}, {"min", *std::min_element(v.begin(), v.end())}, {"max", *std::max_element(v.begin(), v.end())}};
      return j;
    };
    out["noise_floor"][cond] = {{"cyclictest_again", spread(ratios_again)}, {"dds_one_hop_again", spread(ratios_hop_again)},
                                {"flightd_per_pair", spread(ratios)}};
    out["cyclictest"][cond] = median_figures(cyc);
    out["cyclictest_beside_stack"][cond] = median_figures(cyc_beside);
    out["flightd"][cond] = median_figures(fd);
    out["flightd"][cond]["ratio"] = ratio;
    out["flightd"][cond]["ratio_beside_stack"] = ratio_beside;
    out["flightd"][cond]["overruns"] = overruns;
    out["e2e"][cond] = median_figures(e2e);
    out["mocap_transport"][cond] = median_figures(transport);
    out["cycle_time"][cond] = median_figures(cycle);
    out["dds_one_hop"][cond] = median_figures(ping);
    out["dds_half_round_trip"][cond] = median_figures(half_rtt);
    out["dds_bare_chain"][cond] = median_figures(chain);
    out["dds_bare_chain"][cond]["hops"] = kHops;
    if (!rt_runs.empty()) {
      out["e2e_estimate_rt_sensor"][cond] = median_figures(each(rt_runs, &StackRun::e2e));
      out["mocap_transport_estimate_rt_sensor"][cond] = median_figures(each(rt_runs, &StackRun::transport));
      out["dds_one_hop_fifo"][cond] = median_figures(ping_rt);
      out["dds_one_hop_fifo_during_estimate_rt_sensor"][cond] = median_figures(each(rt_runs, &StackRun::ping_during));
      out["sensor_path_estimate_rt_sensor"][cond] = median_path(rt_runs);
      out["estimate_rt_sensor"][cond] = {{"overruns", total(rt_runs, &StackRun::overruns)},
                                         {"trigger_timeouts", total(rt_runs, &StackRun::trigger_timeouts)},
                                         {"priority", sensor_priority}};
    }
    if (!est_runs.empty()) {
      out["e2e_estimate"][cond] = median_figures(each(est_runs, &StackRun::e2e));
      out["wake_estimate"][cond] = median_figures(each(est_runs, &StackRun::wake));
      out["cycle_time_estimate"][cond] = median_figures(each(est_runs, &StackRun::cycle));
      out["mocap_transport_estimate"][cond] = median_figures(each(est_runs, &StackRun::transport));
      out["dds_one_hop_during_estimate"][cond] = median_figures(each(est_runs, &StackRun::ping_during));
      out["sensor_path_estimate"][cond] = median_path(est_runs);
      out["estimate_trigger"][cond] = {{"overruns", total(est_runs, &StackRun::overruns)},
                                       {"trigger_timeouts", total(est_runs, &StackRun::trigger_timeouts)},
                                       {"cycles", total(est_runs, &StackRun::cycles)}};
    }
    {
      const double target = (kHops + 1) * out["dds_one_hop"][cond]["p99_us"].get<double>();
      out["e2e_target_us"][cond] = target;
      out["e2e_target_met"][cond] = {{"timer", out["e2e"][cond]["p99_us"].get<double>() < target},
                                     {"bare_chain", out["dds_bare_chain"][cond]["p99_us"].get<double>() < target}};
      if (!est_runs.empty()) out["e2e_target_met"][cond]["estimate"] = out["e2e_estimate"][cond]["p99_us"].get<double>() < target;
      if (!rt_runs.empty()) {
        const double rt_p99 = out["e2e_estimate_rt_sensor"][cond]["p99_us"].get<double>();
        out["e2e_target_met"][cond]["estimate_rt_sensor"] = rt_p99 < target;
        // Against the hop measured with the same scheduling as the sensor path.
        const double fifo_target = (kHops + 1) * out["dds_one_hop_fifo"][cond]["p99_us"].get<double>();
        out["e2e_target_fifo_us"][cond] = fifo_target;
        out["e2e_target_met"][cond]["estimate_rt_sensor_vs_fifo_hop"] = rt_p99 < fifo_target;
      }
    }
    plot["cyclictest " + cond] = cyc;
    plot["cyclictest beside the stack " + cond] = cyc_beside;
    plot["flightd " + cond] = fd;
  }
  pong.stop();

  utsname u{};
  uname(&u);
  out["machine"] = {{"cores", std::thread::hardware_concurrency()}, {"kernel", std::string(u.release)}};
  std::printf("\nwake-up latency (us), median over %d pairs of %.0f s runs, interval %d us, priority %d, CPU %d\n", pairs, seconds,
              interval_us, priority, cpu);
  std::printf("%-6s %-22s %9s %9s %9s %9s\n", "", "", "p50", "p99", "p99.9", "max");
  for (const auto& [cond, _] : out["flightd"].items()) {
    auto row = [&](const std::string& name, const json& j, const char* unit) {
      std::printf("%-6s %-22s %9.1f%s %8.1f%s %8.1f%s %8.1f%s\n", cond.c_str(), name.c_str(), j["p50_us"].get<double>(), unit,
                  j["p99_us"].get<double>(), unit, j["p999_us"].get<double>(), unit, j["max_us"].get<double>(), unit);
    };
    // A mocap sample's age at each stage, so that a missed target says which hop took the time.
    auto print_path = [&](const json& path) {
      static const std::pair<const char*, const char*> kStages[] = {
          {"sim_written", "  age: written by sim"}, {"at_mocap", "  age: at flight-mocap"}, {"at_estimator", "  age: at estimator"}};
      for (const auto& [k, name] : kStages)
        if (path.contains(k)) row(name, path[k], " ");
    };
    row("cyclictest", out["cyclictest"][cond], " ");
    row("cyclictest beside stack", out["cyclictest_beside_stack"][cond], " ");
    row("flightd", out["flightd"][cond], " ");
    auto ratio_row = [&](const char* name, const json& r) {
      std::printf("%-6s %-22s %8.2fx %8.2fx %8.2fx %8.2fx\n", cond.c_str(), name, r["p50_us"].get<double>(), r["p99_us"].get<double>(),
                  r["p999_us"].get<double>(), r["max_us"].get<double>());
    };
    ratio_row("ratio flightd/cyclictest", out["flightd"][cond]["ratio"]);
    ratio_row("  ... /cyclictest beside", out["flightd"][cond]["ratio_beside_stack"]);
    // What the host alone makes of a ratio: the same tool again at the pair's end, median of the
    // pairs and [min..max] over pairs, beside flightd's own per-pair range.
    auto floor_row = [&](const char* name, const json& f) {
      std::printf("%-6s %-22s", cond.c_str(), name);
      for (const char* k : {"p50_us", "p99_us", "p999_us", "max_us"})
        std::printf(" %5.2fx [%.2f..%.2f]", f[k]["median"].get<double>(), f[k]["min"].get<double>(), f[k]["max"].get<double>());
      std::printf("\n");
    };
    floor_row("  flightd per pair", out["noise_floor"][cond]["flightd_per_pair"]);
    floor_row("noise: cyclictest again", out["noise_floor"][cond]["cyclictest_again"]);
    floor_row("noise: one hop again", out["noise_floor"][cond]["dds_one_hop_again"]);
    row("cycle time", out["cycle_time"][cond], " ");
    if (out.contains("cycle_time_by_plugin") && out["cycle_time_by_plugin"].contains(cond)) {
      std::string missed;
      for (const auto& [plugin, f] : out["cycle_time_by_plugin"][cond].items()) {
        row("  " + plugin, f, " ");
        if (f["p99_us"].get<double>() >= kCycleTargetUs) missed += " " + plugin;
      }
      std::printf("%-6s cycle time p99 target %.0f us with each plugin: %s\n", cond.c_str(), kCycleTargetUs,
                  missed.empty() ? "met by all" : ("missed by" + missed).c_str());
    }
    row("sensor to actuator", out["e2e"][cond], " ");
    row("  of it: mocap->flightd", out["mocap_transport"][cond], " ");
    row("DDS one hop", out["dds_one_hop"][cond], " ");
    row("  (half a round trip)", out["dds_half_round_trip"][cond], " ");
    row(std::string("DDS bare chain, ") + std::to_string(kHops) + " hops", out["dds_bare_chain"][cond], " ");
    if (out.contains("e2e_estimate") && out["e2e_estimate"].contains(cond)) {
      row("trigger estimate: wake", out["wake_estimate"][cond], " ");
      row("  cycle time", out["cycle_time_estimate"][cond], " ");
      row("  sensor to actuator", out["e2e_estimate"][cond], " ");
      row("    of it: mocap->flightd", out["mocap_transport_estimate"][cond], " ");
      row("  DDS one hop meanwhile", out["dds_one_hop_during_estimate"][cond], " ");
      print_path(out["sensor_path_estimate"][cond]);
      const auto& t = out["estimate_trigger"][cond];
      std::printf("%-6s %-22s %llu trigger timeouts, %llu overruns in %llu cycles\n", cond.c_str(), "",
                  t["trigger_timeouts"].get<unsigned long long>(), t["overruns"].get<unsigned long long>(),
                  t["cycles"].get<unsigned long long>());
    }
    if (out.contains("e2e_estimate_rt_sensor") && out["e2e_estimate_rt_sensor"].contains(cond)) {
      row("+ RT sensor path: e2e", out["e2e_estimate_rt_sensor"][cond], " ");
      row("    of it: mocap->flightd", out["mocap_transport_estimate_rt_sensor"][cond], " ");
      row("DDS one hop, FIFO", out["dds_one_hop_fifo"][cond], " ");
      row("  FIFO hop meanwhile", out["dds_one_hop_fifo_during_estimate_rt_sensor"][cond], " ");
      print_path(out["sensor_path_estimate_rt_sensor"][cond]);
    }
    const auto& met = out["e2e_target_met"][cond];
    std::printf("%-6s sensor to actuator p99 target %d x one hop p99 = %.0f us: timer %s", cond.c_str(), kHops + 1,
                out["e2e_target_us"][cond].get<double>(), met["timer"].get<bool>() ? "met" : "missed");
    if (met.contains("estimate")) std::printf(", estimate %s", met["estimate"].get<bool>() ? "met" : "missed");
    std::printf(", the bare %d-hop chain alone %s", kHops, met["bare_chain"].get<bool>() ? "met" : "missed");
    if (met.contains("estimate_rt_sensor"))
      std::printf(", estimate + RT sensor path %s (against %d x the FIFO hop p99 = %.0f us: %s)",
                  met["estimate_rt_sensor"].get<bool>() ? "met" : "missed", kHops + 1,
                  out["e2e_target_fifo_us"][cond].get<double>(), met["estimate_rt_sensor_vs_fifo_hop"].get<bool>() ? "met" : "missed");
    std::printf("\n");
  }
  write_plot(plot_path, plot);
  std::printf("plot: %s\n", plot_path.c_str());
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return failures == 0 ? 0 : 1;
}
