#pragma once
// flightd's side of systemd's notify protocol (Type=notify, WatchdogSec=). Without NOTIFY_SOCKET
// (started by hand, by flight-sitl or by a test) every call is a no-op.
//
// The watchdog is fed only while the control loop proves it is alive: its cycle counter has
// advanced since the last ping and it has not overrun more than a bounded share of its deadlines.
// A process that merely answers signals but whose RT thread is stuck (a plugin in an endless
// loop, a priority inversion, a starved core) is then killed and restarted by systemd instead of
// holding the motors at their last command.
#include <cstdint>
#include <string>
#include <string_view>

namespace flight::daemon {

// What the loop's snapshot says about its health at one instant.
struct Heartbeat {
  uint64_t cycles = 0;    // LoopSnapshot::core.cycles
  uint64_t overruns = 0;  // LoopSnapshot::overruns (reset by `flightctl stats reset`)
};

struct WatchdogPolicy {
  // Lockstep: the simulator owns time, so a still loop is the simulator's doing, not a fault.
  bool require_progress = true;
  // Missed deadlines allowed per window, as a share of the cycles the window should hold.
  double max_overrun_ratio = 0.1;
  double loop_rate_hz = 500.0;
};

struct WatchdogVerdict {
  bool feed = false;
  std::string reason;  // empty when fed
};

// Pure: decides whether the window from `before` to `now` (window_s of wall time) shows a healthy
// loop. A counter that went backwards was reset; it then counts from zero.
WatchdogVerdict judge_heartbeat(const Heartbeat& before, const Heartbeat& now, double window_s, const WatchdogPolicy& p);

class ServiceNotifier {
 public:
  // Reads NOTIFY_SOCKET / WATCHDOG_USEC through libsystemd; FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO
  // (from the unit's Environment=) overrides policy.max_overrun_ratio.
  explicit ServiceNotifier(WatchdogPolicy policy);

  bool notify_enabled() const { return notify_; }
  bool watchdog_enabled() const { return watchdog_usec_ != 0; }

  // Everything the loop needs is up (DDS, the plugin): READY=1 + STATUS= go out at the first tick
  // that sees the loop's cycle counter move, so that a loop stuck before its first cycle (memory
  // locking, RT set-up) is caught by TimeoutStartSec= and systemd never calls it ready.
  void ready(std::string_view status);
  void stopping(std::string_view status);  // STOPPING=1 + STATUS=
  // Call often (every ≤100 ms) from a non-RT thread with the newest heartbeat; pings WATCHDOG=1 at
  // half the watchdog period when the window was healthy. Returns the verdict of the last window.
  // Until READY=1 is sent the watchdog is pinged regardless: start-up is TimeoutStartSec='s job.
  const WatchdogVerdict& tick(const Heartbeat& hb, int64_t now_ns);

 private:
  void send(const std::string& state);

  WatchdogPolicy policy_;
  bool notify_ = false;
  uint64_t watchdog_usec_ = 0;
  std::string ready_status_;
  bool ready_pending_ = false;
  bool ready_sent_ = false;
  int64_t window_start_ns_ = -1;
  Heartbeat window_start_;
  WatchdogVerdict last_;
  bool last_logged_feed_ = true;
};

}  // namespace flight::daemon
