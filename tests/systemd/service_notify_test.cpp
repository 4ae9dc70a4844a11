// The watchdog's decision: fed only while the loop's cycle counter advances and its overruns stay
// within the bound; and no notification at all outside systemd.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "service_notify.hpp"

using flight::daemon::Heartbeat;
using flight::daemon::judge_heartbeat;
using flight::daemon::ServiceNotifier;
using flight::daemon::WatchdogPolicy;

namespace {
WatchdogPolicy realtime_500hz() { return {true, 0.1, 500.0}; }
}  // namespace

TEST(WatchdogVerdict, AdvancingLoopWithoutOverrunsIsFed) {
  const auto v = judge_heartbeat({1000, 0}, {1500, 0}, 1.0, realtime_500hz());
  EXPECT_TRUE(v.feed);
  EXPECT_TRUE(v.reason.empty());
}

TEST(WatchdogVerdict, StillLoopIsNotFed) {
  const auto v = judge_heartbeat({1000, 3}, {1000, 3}, 1.0, realtime_500hz());
  EXPECT_FALSE(v.feed);
  EXPECT_NE(v.reason.find("heartbeat stopped"), std::string::npos) << v.reason;
}

TEST(WatchdogVerdict, OverrunsAtTheBoundAreFedAboveAreNot) {
  // 500 Hz over 1 s: 500 cycles expected, 10 % of them = 50 overruns allowed.
  EXPECT_TRUE(judge_heartbeat({0, 0}, {450, 50}, 1.0, realtime_500hz()).feed);
  const auto v = judge_heartbeat({0, 0}, {449, 51}, 1.0, realtime_500hz());
  EXPECT_FALSE(v.feed);
  EXPECT_NE(v.reason.find("overran 51"), std::string::npos) << v.reason;
}

TEST(WatchdogVerdict, OverrunsAreCountedPerWindowNotInTotal) {
  // 10'000 overruns long ago, none in this window.
  EXPECT_TRUE(judge_heartbeat({5000, 10'000}, {5500, 10'000}, 1.0, realtime_500hz()).feed);
}

TEST(WatchdogVerdict, ResetCounterCountsFromZero) {
  // `flightctl stats reset` zeroes overruns: 2 since the reset is within the bound, 200 is not.
  EXPECT_TRUE(judge_heartbeat({5000, 900}, {5500, 2}, 1.0, realtime_500hz()).feed);
  EXPECT_FALSE(judge_heartbeat({5000, 900}, {5500, 200}, 1.0, realtime_500hz()).feed);
}

TEST(WatchdogVerdict, OneLateWakeUpIsAlwaysTolerated) {
  // A 1 ms window at 50 Hz expects 0.05 cycles: the bound must not round down to zero.
  const WatchdogPolicy p{true, 0.1, 50.0};
  EXPECT_TRUE(judge_heartbeat({0, 0}, {1, 1}, 0.001, p).feed);
  EXPECT_FALSE(judge_heartbeat({0, 0}, {1, 2}, 0.001, p).feed);
}

TEST(WatchdogVerdict, LockstepLoopMayStandStill) {
  WatchdogPolicy p = realtime_500hz();
  p.require_progress = false;
  EXPECT_TRUE(judge_heartbeat({7, 0}, {7, 0}, 1.0, p).feed);
}

TEST(ServiceNotifierTest, OutsideSystemdNothingIsEnabled) {
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  ServiceNotifier n(realtime_500hz());
  EXPECT_FALSE(n.notify_enabled());
  EXPECT_FALSE(n.watchdog_enabled());
  n.ready("test");  // must not fail or block without a socket
  EXPECT_TRUE(n.tick({0, 0}, 0).reason.empty());
}

// A stand-in for systemd's notify socket: what flightd sends, datagram by datagram.
class NotifySocket {
 public:
  NotifySocket() {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    path_ = "/tmp/flight-notify-test-" + std::to_string(getpid());
    unlink(path_.c_str());
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::snprintf(a.sun_path, sizeof a.sun_path, "%s", path_.c_str());
    ok_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~NotifySocket() {
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
  }
  bool ok() const { return ok_; }
  const std::string& path() const { return path_; }
  std::vector<std::string> drain() {
    std::vector<std::string> out;
    char buf[4096];
    ssize_t n;
    while ((n = recv(fd_, buf, sizeof buf, 0)) > 0) out.emplace_back(buf, static_cast<size_t>(n));
    return out;
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
  std::string path_;
};

TEST(ServiceNotifierTest, ReadyAndWatchdogPingsOnlyWhileHealthy) {
  NotifySocket sock;
  ASSERT_TRUE(sock.ok());
  setenv("NOTIFY_SOCKET", sock.path().c_str(), 1);
  setenv("WATCHDOG_USEC", "2000000", 1);  // 2 s: a window every 1 s
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  ServiceNotifier n(realtime_500hz());
  ASSERT_TRUE(n.notify_enabled());
  ASSERT_TRUE(n.watchdog_enabled());

  constexpr int64_t s = 1'000'000'000;
  n.ready("running pid_cascade");
  // Not ready before the loop's first cycle; start-up keeps the watchdog quiet meanwhile.
  n.tick({0, 0}, 8 * s);
  auto got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");
  n.tick({0, 0}, 8 * s + s / 2);  // inside the half period: nothing
  EXPECT_TRUE(sock.drain().empty());

  n.tick({10, 0}, 10 * s);  // the loop has cycled: READY, and the first judged window opens
  got = sock.drain();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_NE(got[0].find("READY=1"), std::string::npos);
  EXPECT_NE(got[0].find("STATUS=running pid_cascade"), std::string::npos);
  EXPECT_EQ(got[1], "WATCHDOG=1");
  n.tick({300, 0}, 10 * s + s / 2);  // inside the window: nothing
  EXPECT_TRUE(sock.drain().empty());

  EXPECT_TRUE(n.tick({500, 0}, 11 * s).feed);  // healthy window: ping
  got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");

  EXPECT_FALSE(n.tick({500, 0}, 12 * s).feed);  // loop stood still: no ping, a status instead
  got = sock.drain();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].rfind("STATUS=unhealthy", 0), 0u) << got[0];

  EXPECT_TRUE(n.tick({1000, 0}, 13 * s).feed);  // recovered: pings again
  got = sock.drain();
  ASSERT_GE(got.size(), 1u);
  EXPECT_EQ(got[0], "WATCHDOG=1");

  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
}

TEST(ServiceNotifierTest, OverrunRatioFromTheUnitsEnvironment) {
  NotifySocket sock;
  ASSERT_TRUE(sock.ok());
  setenv("NOTIFY_SOCKET", sock.path().c_str(), 1);
  setenv("WATCHDOG_USEC", "2000000", 1);
  unsetenv("WATCHDOG_PID");
  setenv("FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO", "0.5", 1);
  ServiceNotifier n(realtime_500hz());
  constexpr int64_t s = 1'000'000'000;
  n.ready("test");
  n.tick({1, 0}, 0);
  // 200 overruns in 1 s at 500 Hz: over the default 10 %, within the unit's 50 %.
  EXPECT_TRUE(n.tick({300, 200}, s).feed);
  unsetenv("FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO");
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
}
