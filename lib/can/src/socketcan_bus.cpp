#include "flight/can/socketcan_bus.hpp"

#include <cerrno>
#include <cstring>

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "port_util.hpp"

namespace flight::can {

namespace {
class SocketCanPort final : public CanPort {
 public:
  SocketCanPort(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  ~SocketCanPort() override { ::close(fd_); }

  bool send(const CanFrame& f, std::string* err) override {
    can_frame k{};
    k.can_id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
    k.can_dlc = f.len > 8 ? 8 : f.len;
    std::memcpy(k.data, f.data.data(), k.can_dlc);
    const ssize_t n = ::write(fd_, &k, sizeof k);
    if (n != static_cast<ssize_t>(sizeof k)) {
      ++counters_.send_errors;
      if (err) *err = name_ + ": write: " + (n < 0 ? std::strerror(errno) : std::string("short write"));
      return false;
    }
    ++counters_.sent;
    return true;
  }

  int receive(CanFrame& f, int timeout_ms, std::string* err) override {
    for (;;) {
      if (const int r = detail::wait_readable(fd_, timeout_ms, name_, err); r <= 0) return r;
      can_frame k{};
      // SO_RXQ_OVFL: the kernel attaches how many frames it has dropped on this socket so far
      // because its receive queue was full; the difference is our overrun count.
      iovec iov{&k, sizeof k};
      alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof control;
      const ssize_t n = ::recvmsg(fd_, &msg, 0);
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); n >= 0 && c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t dropped = 0;
          std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
          counters_.overruns = dropped;
        }
      }
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) return 0;
        if (err) *err = name_ + ": read: " + std::strerror(errno);
        return -1;
      }
      if (n != static_cast<ssize_t>(sizeof k)) continue;
      if (k.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) continue;
      f = CanFrame{};
      f.extended = (k.can_id & CAN_EFF_FLAG) != 0;
      f.id = f.extended ? (k.can_id & CAN_EFF_MASK) : (k.can_id & CAN_SFF_MASK);
      f.len = k.can_dlc > 8 ? 8 : k.can_dlc;
      std::memcpy(f.data.data(), k.data, f.len);
      f.stamp_ns = detail::monotonic_ns();
      ++counters_.received;
      return 1;
    }
  }

  PortCounters counters() const override { return counters_; }
  std::string name() const override { return name_; }

 private:
  int fd_;
  std::string name_;
  PortCounters counters_;
};
}  // namespace

std::unique_ptr<CanPort> open_socketcan(const std::string& interface, std::string& err) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    err = "CAN interface name '" + interface + "' is empty or too long";
    return nullptr;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    err = errno == EAFNOSUPPORT
              ? "this kernel has no SocketCAN (socket(PF_CAN) failed: address family not supported); "
                "load the can and can-raw modules"
              : std::string("socket(PF_CAN): ") + std::strerror(errno);
    return nullptr;
  }
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    err = "CAN interface " + interface + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    err = "bind to " + interface + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  }
  // Bus errors are reported by the driver counters, not as frames this node has to parse.
  can_err_mask_t no_errors = 0;
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &no_errors, sizeof no_errors);
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  return std::make_unique<SocketCanPort>(fd, interface);
}

}  // namespace flight::can
