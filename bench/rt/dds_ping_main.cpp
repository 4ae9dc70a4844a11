// flight-dds-ping: the bare one-hop Fast DDS ping-pong of dds_ping.cpp as its own program, so that
// a script can run the two ends as separate processes under different DDS settings (security on
// or off, see bench/net/security_cost.sh).
//   flight-dds-ping pong --domain D          echoes until SIGTERM
//   ... [--priority P]                       both: the DDS delivery threads (and the sender) at SCHED_FIFO P
//   flight-dds-ping pong --stage K --hops N  stage K of a chain of N pongs: the ping's one-way
//                                            time is then that of N bare hops in a row
//   flight-dds-ping ping --domain D [--seconds S] [--rate HZ] [--one-way]
//                                            prints half round trips (--one-way: the time to the
//                                            chain's last stage): n p50 p90 p99 p999 max (us)
#include <algorithm>
#include <cstdio>
#include <vector>

#include <CLI/CLI.hpp>

#include "dds_ping.hpp"

int main(int argc, char** argv) {
  CLI::App app{"flight-dds-ping: one-hop Fast DDS latency, ping and pong in separate processes"};
  int domain = 0, priority = 0, stage = 0, hops = 1;
  double seconds = 5.0, rate = 500.0;
  app.require_subcommand(1);
  auto* pong = app.add_subcommand("pong", "echo every ping until SIGTERM");
  auto* ping = app.add_subcommand("ping", "send pings, print one-way latency percentiles");
  for (auto* c : {pong, ping}) {
    c->add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
    c->add_option("--priority", priority, "SCHED_FIFO priority of the delivery threads and the sender (0: SCHED_OTHER)")
        ->check(CLI::Range(0, 98));
  }
  pong->add_option("--stage", stage, "this pong's place in a chain (0: the one the ping sends to)")->check(CLI::Range(0, 15));
  pong->add_option("--hops", hops, "the chain's length (the last stage answers the ping)")->check(CLI::Range(1, 16));
  ping->add_option("--seconds", seconds, "how long to send")->check(CLI::PositiveNumber);
  ping->add_option("--rate", rate, "pings per second")->check(CLI::Range(1.0, 10000.0));
  bool one_way = false;
  ping->add_flag("--one-way", one_way, "print the one-way times to the chain's last stage, not half round trips");
  CLI11_PARSE(app, argc, argv);
  if (pong->parsed()) {
    if (stage >= hops) {
      std::fprintf(stderr, "flight-dds-ping: --stage %d is not in a chain of %d\n", stage, hops);
      return 2;
    }
    return flight::bench::run_pong(domain, priority, stage, hops);
  }
  // Half round trips, as bench/net/security_cost.sh has always compared them; --one-way: the
  // time to the last stage (the whole chain).
  const auto result = flight::bench::run_ping(domain, seconds, rate, priority);
  std::vector<double> us = one_way ? result.one_way_us : result.half_rtt_us;
  if (us.empty()) {
    std::fprintf(stderr, "flight-dds-ping: no pong answered on domain %d\n", domain);
    return 1;
  }
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us[std::min(us.size() - 1, static_cast<size_t>(p * static_cast<double>(us.size())))]; };
  std::printf("%zu %.1f %.1f %.1f %.1f %.1f\n", us.size(), q(0.5), q(0.9), q(0.99), q(0.999), us.back());
  return 0;
}
