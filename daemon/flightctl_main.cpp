// flightctl: command-line client of flightd. Sends one ControlRequest, waits for the matching
// ControlReply and prints it (text, or --json for scripts). Exit 0 when flightd said ok, 1 when it
// refused, 2 when it could not be reached.
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <iostream>
#include <fstream>
#include <iterator>
#include <mutex>
#include <random>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "flight/dds/participant.hpp"
#include "flight/dds/topics.hpp"
#include "flight/msg/ControlReplyPubSubTypes.h"
#include "flight/msg/ControlRequestPubSubTypes.h"
#include "flight/rt/rt_thread.hpp"

namespace fm = flight::msg;

namespace {

void print_status_text(const nlohmann::json& j) {
  std::cout << "mode        " << j.value("mode", "?") << (j.value("armed", false) ? " (armed)" : "") << "\n"
            << "controller  " << j.value("controller", "") << "\n"
            << "mission     phase " << j.value("mission_phase", -1)
            << (j.value("mission_complete", false) ? ", complete" : "") << "\n"
            << "cycles      " << j.value("cycles", 0) << ", overruns " << j.value("overruns", 0)
            << ", estimates rejected " << j.value("estimate_rejected", 0) << ", plugin errors "
            << j.value("plugin_errors", 0) << ", ground setpoints rejected " << j.value("ground_setpoint_rejected", 0)
            << ", trigger timeouts " << j.value("trigger_timeouts", 0) << "\n";
  for (const char* k : {"wake_latency", "cycle_time", "input_age"}) {
    if (!j.contains(k)) continue;
    const auto& t = j[k];
    std::printf("%-11s p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us  (%llu)\n", k, t.value("p50_us", 0.0),
                t.value("p99_us", 0.0), t.value("p999_us", 0.0), t.value("max_us", 0.0),
                static_cast<unsigned long long>(t.value("count", 0ULL)));
  }
  std::cout << "rt          " << j.value("rt", "") << "\n"
            << "last event  " << j.value("last_event", "") << "\n";
}

// One line per timing, then (with --hist) each histogram as bars on a log scale of latency.
void print_stats_text(const nlohmann::json& j, bool hist) {
  std::printf("cycles %llu, overruns %llu, estimates rejected %llu, plugin errors %llu, dropped outputs %llu, trigger timeouts %llu\n",
              static_cast<unsigned long long>(j.value("cycles", 0ULL)), static_cast<unsigned long long>(j.value("overruns", 0ULL)),
              static_cast<unsigned long long>(j.value("estimate_rejected", 0ULL)),
              static_cast<unsigned long long>(j.value("plugin_errors", 0ULL)),
              static_cast<unsigned long long>(j.value("dropped_outputs", 0ULL)),
              static_cast<unsigned long long>(j.value("trigger_timeouts", 0ULL)));
  std::printf("%-20s %10s %10s %10s %10s %10s\n", "(us)", "p50", "p99", "p99.9", "max", "count");
  const auto& hs = j["histograms"];
  for (const auto& [name, h] : hs.items())
    std::printf("%-20s %10.1f %10.1f %10.1f %10.1f %10llu\n", name.c_str(), h.value("p50_us", 0.0), h.value("p99_us", 0.0),
                h.value("p999_us", 0.0), h.value("max_us", 0.0), static_cast<unsigned long long>(h.value("count", 0ULL)));
  if (!hist) return;
  for (const auto& [name, h] : hs.items()) {
    std::printf("\n%s\n", name.c_str());
    unsigned long long peak = 1;
    for (const auto& b : h["buckets"]) peak = std::max(peak, b[1].get<unsigned long long>());
    for (const auto& b : h["buckets"]) {
      const auto n = b[1].get<unsigned long long>();
      const int bar = static_cast<int>(50.0 * static_cast<double>(n) / static_cast<double>(peak) + 0.5);
      std::printf("  <= %9.1f us %10llu %s\n", b[0].get<double>(), n, std::string(static_cast<size_t>(std::max(bar, 1)), '#').c_str());
    }
  }
}

void print_plugins_text(const nlohmann::json& j) {
  std::printf("active   %s\n", j.value("active", "").c_str());
  std::printf("warm     %s\n", j.value("warm", "").empty() ? "-" : j.value("warm", "").c_str());
  if (!j.value("shadow", "").empty()) std::printf("shadow   %s\n", j.value("shadow", "").c_str());
  std::printf("loaded:\n");
  for (const auto& p : j["loaded"])
    std::printf("  %-26s %-8s %-9s %s\n", p.value("name", "").c_str(), p.value("version", "").c_str(),
                p.value("role", "").c_str(), p.value("path", "").c_str());
  std::printf("installed:");
  for (const auto& n : j["installed"]) std::printf(" %s", n.get<std::string>().c_str());
  std::printf("\nswaps:\n");
  for (const auto& w : j["swaps"])
    std::printf("  %-22s -> %-24s %s  (output step %.4f, deviation %.4f m, missed %llu)\n", w.value("from", "?").c_str(),
                w.value("to", "?").c_str(), w.value("result", "").c_str(), w.value("output_step", 0.0),
                w.value("deviation_m", 0.0), w.value("missed_cycles", 0ull));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flightctl: talk to flightd"};
  app.require_subcommand(1);
  bool json = false;
  int domain = 0;
  double timeout_s = 3.0;
  app.add_flag("--json", json, "print the reply as JSON");
  app.add_option("--domain", domain, "DDS domain id (FLIGHT_DOMAIN_ID overrides)");
  app.add_option("--timeout", timeout_s, "seconds to wait for flightd");

  fm::ControlRequest req;
  auto* status = app.add_subcommand("status", "show mode, controller, loop statistics");
  auto* arm = app.add_subcommand("arm", "arm the motors (needs a valid estimate)");
  auto* disarm = app.add_subcommand("disarm", "stop the motors");
  auto* land = app.add_subcommand("land", "descend where it is and disarm on touch-down");
  auto* follow = app.add_subcommand("follow", "track the ground station's setpoint stream (flight/ground_setpoint)");
  auto* setpoint = app.add_subcommand("setpoint", "fly to a position (world ENU, m)");
  std::vector<double> pos;
  double yaw = 0.0;
  setpoint->add_option("position", pos, "x y z")->expected(3)->required();
  setpoint->add_option("--yaw", yaw, "yaw in rad");
  auto* stats = app.add_subcommand("stats", "loop timing: wake-up latency, cycle time, input age, sensor to actuator");
  bool hist = false, reset = false;
  stats->add_flag("--hist", hist, "print every histogram");
  stats->add_flag("--reset", reset, "clear the histograms after reading them (starts a new window)");
  auto* mission = app.add_subcommand("mission", "fly a mission file");
  std::string mission_file;
  mission->add_option("file", mission_file, "mission YAML (path as flightd sees it)")->required();
  auto* swap = app.add_subcommand("swap", "hot-swap the controller in flight (vetted, shadow-run, bumpless, rolled back on misbehaviour)");
  std::string swap_plugin, swap_params;
  swap->add_option("plugin", swap_plugin, "plugin name (in flightd's plugin directory) or path")->required();
  swap->add_option("--params", swap_params, "params file (YAML) for the new controller, read here and sent");
  auto* plugins = app.add_subcommand("plugins", "controllers loaded (active, warm, shadow), installed, and every swap so far");
  CLI11_PARSE(app, argc, argv);

  if (swap->parsed()) {
    std::string text;
    if (!swap_params.empty()) {
      std::ifstream f(swap_params);
      if (!f) {
        std::cerr << "flightctl: cannot read " << swap_params << "\n";
        return 2;
      }
      text.assign(std::istreambuf_iterator<char>(f), {});
    }
    req.kind(fm::REQUEST_SWAP);
    req.argument(swap_plugin + "\n" + text);
    // Vetting and the shadow run take a few seconds; wait for them unless told otherwise.
    if (app.get_option("--timeout")->count() == 0) timeout_s = 15.0;
  }
  if (plugins->parsed()) req.kind(fm::REQUEST_PLUGINS);
  if (status->parsed()) req.kind(fm::REQUEST_STATUS);
  if (arm->parsed()) req.kind(fm::REQUEST_ARM);
  if (disarm->parsed()) req.kind(fm::REQUEST_DISARM);
  if (land->parsed()) req.kind(fm::REQUEST_LAND);
  if (follow->parsed()) req.kind(fm::REQUEST_FOLLOW);
  if (setpoint->parsed()) {
    req.kind(fm::REQUEST_SETPOINT);
    req.position_m({pos[0], pos[1], pos[2]});
    req.yaw_rad(yaw);
  }
  if (stats->parsed()) {
    req.kind(fm::REQUEST_STATS);
    if (reset) req.argument("reset");
  }
  if (mission->parsed()) {
    req.kind(fm::REQUEST_MISSION);
    req.argument(mission_file);
  }

  std::string err;
  const int dom = flight::dds::domain_id(domain);
  auto participant = flight::dds::Participant::create(dom, "flightctl", err);
  if (!participant) {
    std::cerr << "flightctl: " << err << "\n";
    return 2;
  }
  std::mutex m;
  std::condition_variable cv;
  bool got = false;
  fm::ControlReply reply;
  std::random_device rd;
  const uint32_t client = rd();
  const uint64_t request_id = (static_cast<uint64_t>(rd()) << 32) | rd();
  using flight::dds::QosKind;
  auto reader = participant->reader<fm::ControlReply, fm::ControlReplyPubSubType>(
      flight::dds::topic::control_reply, QosKind::request,
      [&](const fm::ControlReply& r) {
        if (r.client_id() != client || r.request_id() != request_id) return;
        std::lock_guard<std::mutex> l(m);
        reply = r;
        got = true;
        cv.notify_one();
      },
      err);
  auto writer = participant->writer<fm::ControlRequest, fm::ControlRequestPubSubType>(
      flight::dds::topic::control_request, QosKind::request, err);
  if (!reader || !writer) {
    std::cerr << "flightctl: " << err << "\n";
    return 2;
  }
  // Discovery first: a request sent before flightd has matched would be lost.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while ((writer->matched() == 0 || reader->matched() == 0) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (writer->matched() == 0 || reader->matched() == 0) {
    std::cerr << "flightctl: no flightd answers on DDS domain " << dom << "\n";
    return 2;
  }
  req.stamp_ns(static_cast<uint64_t>(flight::rt::monotonic_ns()));
  req.client_id(client);
  req.request_id(request_id);
  writer->write(req);
  std::unique_lock<std::mutex> l(m);
  if (!cv.wait_until(l, deadline + std::chrono::seconds(1), [&] { return got; })) {
    std::cerr << "flightctl: flightd did not reply within " << timeout_s << " s\n";
    return 2;
  }
  if (req.kind() == fm::REQUEST_STATS) {
    auto j = nlohmann::json::parse(reply.message(), nullptr, false);
    if (j.is_discarded()) std::cout << reply.message() << "\n";
    else if (json) std::cout << j.dump(2) << "\n";
    else print_stats_text(j, hist);
  } else if (req.kind() == fm::REQUEST_STATUS) {
    auto j = nlohmann::json::parse(reply.message(), nullptr, false);
    if (json) std::cout << (j.is_discarded() ? nlohmann::json{{"ok", reply.ok()}, {"message", reply.message()}} : j).dump(2) << "\n";
    else if (!j.is_discarded()) print_status_text(j);
    else std::cout << reply.message() << "\n";
  } else if (req.kind() == fm::REQUEST_PLUGINS) {
    auto j = nlohmann::json::parse(reply.message(), nullptr, false);
    if (json || j.is_discarded()) std::cout << (j.is_discarded() ? reply.message() : j.dump(2)) << "\n";
    else print_plugins_text(j);
  } else if (json) {
    std::cout << nlohmann::json{{"ok", reply.ok()}, {"message", reply.message()}}.dump() << "\n";
  } else {
    std::cout << (reply.ok() ? "ok: " : "refused: ") << reply.message() << "\n";
  }
  return reply.ok() ? 0 : 1;
}
