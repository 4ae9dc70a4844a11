#pragma once
// When the real-time loop runs a cycle in `trigger: estimate` mode (config.hpp).
//
// The rule, and why:
//  * An estimate that carries a mocap sample no cycle has used yet runs a cycle at once (at least
//    half a period after the previous one). Position is what the mocap brings and what the
//    sensor-to-actuator latency measures; waiting for a timer slot would add up to a period.
//  * Every other cycle is held to a grid of one loop period, and runs at its slot once an estimate
//    newer than the previous cycle has arrived (at the estimate's arrival if that is later).
//    The estimator publishes on every IMU sample and again on every mocap sample, so estimates
//    come faster than the loop rate; a cycle per estimate would step lqr, state_feedback_observer
//    (Tustin) and lpf_pid, which are discrete designs at the configured period, more often than
//    they were designed for (their integrators and observers advance one period per step
//    whatever dt_s says). On the grid they step once per period on average; two cycles are never
//    less than half a period apart, and in a steady stream no more than 1.25 periods.
//  * A mocap cycle re-anchors the grid: its next slot comes 1.25 periods later, and the slots
//    after it a period apart. The mocap sample of a step reaches flightd one DDS hop after the
//    same step's IMU estimate, so a grid anchored exactly on a mocap arrival would see the next
//    mocap sample come just after its slot half of the time (jitter is symmetric) and wait half
//    a period. The quarter-period lag puts the slot where the next mocap sample is due after
//    that sample, so that sample runs the cycle itself.
//  * No new estimate by half a period after the slot: the cycle runs anyway, without a fresh
//    estimate, and is counted as a trigger timeout. The failsafe (stale estimate) only acts in
//    cycles, and with no estimates at all the loop still runs once a period.
//
// No clock and no thread here: the caller tells it what arrived and when, and asks when the next
// cycle is due, so tests drive it with made-up times. Nothing allocates.
#include <cstdint>

namespace flight::daemon {

class EstimateTrigger {
 public:
  enum class Reason { mocap, estimate, timeout };
  struct Due {
    int64_t at_ns = 0;  // the cycle is due at this instant (the wake-up latency is measured from it)
    Reason reason = Reason::timeout;
  };

  explicit EstimateTrigger(int64_t period_ns);

  // The loop starts at now_ns: the first slot is a period later.
  void start(int64_t now_ns);
  // An estimate was handed over at posted_ns, holding mocap samples up to mocap_stamp_ns.
  void on_estimate(int64_t posted_ns, int64_t mocap_stamp_ns);
  [[nodiscard]] Due next() const;
  // The cycle that was due as `due` ran, starting at woke_ns.
  void ran(const Due& due, int64_t woke_ns);

  [[nodiscard]] int64_t period_ns() const { return period_ns_; }
  [[nodiscard]] int64_t min_spacing_ns() const { return period_ns_ / 2; }
  [[nodiscard]] int64_t lag_ns() const { return period_ns_ / 4; }
  [[nodiscard]] int64_t timeout_ns() const { return period_ns_ / 2; }  // after the slot

 private:
  int64_t period_ns_;
  int64_t last_cycle_ns_ = 0;
  int64_t slot_ns_ = 0;
  int64_t used_mocap_ns_ = 0;       // newest mocap sample a cycle has run on
  int64_t pending_mocap_ns_ = 0;    // newest mocap sample handed over
  int64_t first_post_ns_ = -1;      // first estimate since the last cycle (-1: none)
  int64_t first_mocap_post_ns_ = -1;  // first one with a new mocap sample (-1: none)
};

}  // namespace flight::daemon
