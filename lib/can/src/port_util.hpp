// Small pieces the socket-backed ports share.
#pragma once
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include <poll.h>
#include <time.h>

namespace flight::can::detail {

inline int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// 1 readable, 0 nothing within timeout_ms (or a signal), -1 the socket failed (*err says how).
inline int wait_readable(int fd, int timeout_ms, const std::string& name, std::string* err) {
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r == 0) return 0;
  if (r < 0) {
    if (errno == EINTR) return 0;
    if (err) *err = name + ": poll: " + std::strerror(errno);
    return -1;
  }
  if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
    if (err) *err = name + ": the interface went away";
    return -1;
  }
  return 1;
}

}  // namespace flight::can::detail
