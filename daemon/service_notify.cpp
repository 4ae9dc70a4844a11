#include "service_notify.hpp"

#include <cmath>
#include <cstdlib>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>
#include <systemd/sd-daemon.h>

namespace flight::daemon {

namespace {

uint64_t since(uint64_t before, uint64_t now) { return now >= before ? now - before : now; }

}  // namespace

WatchdogVerdict judge_heartbeat(const Heartbeat& before, const Heartbeat& now, double window_s, const WatchdogPolicy& p) {
  const uint64_t cycles = since(before.cycles, now.cycles);
  const uint64_t overruns = since(before.overruns, now.overruns);
  if (p.require_progress && cycles == 0) {
    return {false, fmt::format("control loop heartbeat stopped: no cycle in {:.1f} s", window_s)};
  }
  // At least one overrun is always tolerated: a single late wake-up on a busy machine is not a
  // stuck loop, and a short window would otherwise make the bound zero.
  const double expected = std::max(0.0, window_s * p.loop_rate_hz);
  const auto allowed = static_cast<uint64_t>(std::max(1.0, std::ceil(p.max_overrun_ratio * expected)));
  if (overruns > allowed) {
    return {false, fmt::format("control loop overran {} deadlines in {:.1f} s (at most {} allowed)", overruns, window_s, allowed)};
  }
  return {true, {}};
}

ServiceNotifier::ServiceNotifier(WatchdogPolicy policy) : policy_(policy) {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  notify_ = socket != nullptr && *socket != '\0';
  uint64_t usec = 0;
  // unset_environment = 0: a plugin or child has no use for it, but neither does it hurt.
  if (notify_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
  if (const char* r = std::getenv("FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO"); r != nullptr && *r != '\0') {
    char* end = nullptr;
    const double v = std::strtod(r, &end);
    if (end != r && *end == '\0' && std::isfinite(v) && v >= 0.0) {
      policy_.max_overrun_ratio = v;
    } else {
      spdlog::warn("FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO='{}' is not a ratio >= 0; keeping {}", r, policy_.max_overrun_ratio);
    }
  }
  if (watchdog_enabled()) {
    spdlog::info("systemd watchdog: {} ms, fed while the loop advances with at most {:.0f}% overruns",
                 watchdog_usec_ / 1000, 100.0 * policy_.max_overrun_ratio);
  }
}

void ServiceNotifier::send(const std::string& state) {
  if (!notify_) return;
  if (const int r = sd_notify(0, state.c_str()); r < 0) spdlog::warn("sd_notify failed: error {}", -r);
}

void ServiceNotifier::ready(std::string_view status) {
  ready_status_ = status;
  ready_pending_ = true;
}

void ServiceNotifier::stopping(std::string_view status) { send("STOPPING=1\nSTATUS=" + std::string(status)); }

const WatchdogVerdict& ServiceNotifier::tick(const Heartbeat& hb, int64_t now_ns) {
  const auto half_period_ns = static_cast<int64_t>(watchdog_usec_ * 1000 / 2);
  if (!ready_sent_) {
    if (ready_pending_ && (hb.cycles > 0 || !policy_.require_progress)) {
      send("READY=1\nSTATUS=" + ready_status_);
      ready_sent_ = true;
      ready_pending_ = false;
      window_start_ns_ = -1;  // the first judged window starts now, with the loop running
    } else if (watchdog_enabled() && (window_start_ns_ < 0 || now_ns - window_start_ns_ >= half_period_ns)) {
      window_start_ns_ = now_ns;
      send("WATCHDOG=1");
      return last_;
    }
  }
  if (!watchdog_enabled() || !ready_sent_) return last_;
  if (window_start_ns_ < 0) {
    window_start_ns_ = now_ns;
    window_start_ = hb;
    last_ = {true, {}};
    send("WATCHDOG=1");
    return last_;
  }
  if (now_ns - window_start_ns_ < half_period_ns) return last_;
  const double window_s = static_cast<double>(now_ns - window_start_ns_) * 1e-9;
  last_ = judge_heartbeat(window_start_, hb, window_s, policy_);
  window_start_ns_ = now_ns;
  window_start_ = hb;
  if (last_.feed) {
    send("WATCHDOG=1");
    if (!last_logged_feed_) {
      spdlog::info("control loop healthy again: feeding the systemd watchdog");
      send("STATUS=running");
    }
  } else if (last_logged_feed_) {
    // Said once per change, not per window: the journal should show when it went wrong.
    spdlog::error("not feeding the systemd watchdog: {}", last_.reason);
    send("STATUS=unhealthy: " + last_.reason);
  }
  last_logged_feed_ = last_.feed;
  return last_;
}

}  // namespace flight::daemon
