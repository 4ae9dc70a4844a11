#pragma once
// A bare Fast DDS ping-pong of one hop, the baseline for flightd's sensor-to-actuator latency:
// the pong process stamps every ImuSample it gets with its arrival and echoes it; the ping side
// stamps, sends at a fixed rate, and gets both the one-way time of the hop (ping -> pong; both
// ends read the same CLOCK_MONOTONIC) and half the round trip. The one-way time is what a hop of
// the sensor path is: half a round trip averages two hops, and so understates a single hop's
// tail (a stall in one direction shows at half its length).
#include <vector>

namespace flight::bench {

// Runs until SIGTERM. Returns a process exit code. priority > 0: the threads that deliver the
// pings run SCHED_FIFO at it (Participant::set_delivery_priority), as the sensor path can.
// A chain of `hops` processes, stages 0 .. hops-1, makes run_ping's one-way time that of `hops`
// bare hops in a row (the shape of the sensor path: flight-sim -> flight-mocap -> flight-estimator
// -> flightd), with nothing but DDS in them.
int run_pong(int domain, int priority = 0, int stage = 0, int hops = 1);
struct PingResult {
  std::vector<double> one_way_us;    // ping -> pong (through the whole chain), per sample
  std::vector<double> half_rtt_us;   // round trip / 2, per sample
};
// Sends for `seconds` at `rate_hz` (both empty if no pong answered).
// priority > 0: the sending thread and the threads delivering the pongs run SCHED_FIFO at it.
PingResult run_ping(int domain, double seconds, double rate_hz, int priority = 0);

}  // namespace flight::bench
