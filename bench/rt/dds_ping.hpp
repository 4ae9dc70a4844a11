#pragma once
// A bare Fast DDS ping-pong of one hop, the baseline for flightd's sensor-to-actuator latency:
// the pong process echoes every ImuSample it gets; the ping side stamps, sends at a fixed rate and
// halves each round trip.
#include <vector>

namespace flight::bench {

// Runs until SIGTERM. Returns a process exit code.
int run_pong(int domain);
// Sends for `seconds` at `rate_hz`; one-way latencies in microseconds (empty if no pong answered).
std::vector<double> run_ping(int domain, double seconds, double rate_hz);

}  // namespace flight::bench
