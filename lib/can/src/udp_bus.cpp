#include "flight/can/udp_bus.hpp"

#include <cerrno>
#include <cstring>
#include <random>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "flight/can/socketcan_bus.hpp"
#include "port_util.hpp"

namespace flight::can {

namespace {
constexpr const char* kGroup = "239.255.67.78";
constexpr uint32_t kMagic = 0x464C4341;  // "FLCA"

// On the wire: magic, sender, id, flags (bit 0 extended), len, 8 data bytes; host byte order,
// since both ends are on this machine.
struct Datagram {
  uint32_t magic;
  uint32_t sender;
  uint32_t id;
  uint8_t flags;
  uint8_t len;
  uint8_t data[8];
};

class UdpPort final : public CanPort {
 public:
  UdpPort(int fd, sockaddr_in group, uint32_t self, std::string name)
      : fd_(fd), group_(group), self_(self), name_(std::move(name)) {}
  ~UdpPort() override { ::close(fd_); }

  bool send(const CanFrame& f, std::string* err) override {
    Datagram d{kMagic, self_, f.id, static_cast<uint8_t>(f.extended ? 1 : 0), f.len > 8 ? uint8_t{8} : f.len, {}};
    std::memcpy(d.data, f.data.data(), d.len);
    if (::sendto(fd_, &d, sizeof d, 0, reinterpret_cast<const sockaddr*>(&group_), sizeof group_) != sizeof d) {
      ++counters_.send_errors;
      if (err) *err = name_ + ": sendto: " + std::strerror(errno);
      return false;
    }
    ++counters_.sent;
    return true;
  }

  int receive(CanFrame& f, int timeout_ms, std::string* err) override {
    for (;;) {
      if (const int r = detail::wait_readable(fd_, timeout_ms, name_, err); r <= 0) return r;
      Datagram d{};
      const ssize_t n = ::recv(fd_, &d, sizeof d, 0);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN) return 0;
        if (err) *err = name_ + ": recv: " + std::strerror(errno);
        return -1;
      }
      if (n != sizeof d || d.magic != kMagic || d.sender == self_ || d.len > 8) continue;
      f = CanFrame{};
      f.id = d.id;
      f.extended = d.flags & 1;
      f.len = d.len;
      std::memcpy(f.data.data(), d.data, d.len);
      f.stamp_ns = detail::monotonic_ns();
      ++counters_.received;
      return 1;
    }
  }

  PortCounters counters() const override { return counters_; }
  std::string name() const override { return name_; }

 private:
  int fd_;
  sockaddr_in group_;
  uint32_t self_;
  std::string name_;
  PortCounters counters_;
};
}  // namespace

std::unique_ptr<CanPort> open_udp_bus(int port, std::string& err) {
  const std::string name = "udp:" + std::to_string(port);
  if (port < 1024 || port > 65535) {
    err = name + ": the port must be within 1024..65535";
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) {
    err = name + ": socket: " + std::strerror(errno);
    return nullptr;
  }
  auto fail = [&](const char* what) {
    err = name + ": " + what + ": " + std::strerror(errno);
    ::close(fd);
    return nullptr;
  };
  const int on = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEPORT, &on, sizeof on);
  sockaddr_in any{};
  any.sin_family = AF_INET;
  any.sin_port = htons(static_cast<uint16_t>(port));
  any.sin_addr.s_addr = htonl(INADDR_ANY);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&any), sizeof any) < 0) return fail("bind");
  ip_mreqn join{};
  inet_pton(AF_INET, kGroup, &join.imr_multiaddr);
  join.imr_address.s_addr = htonl(INADDR_LOOPBACK);
  if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &join, sizeof join) < 0) return fail("join the loopback multicast group");
  in_addr lo{};
  lo.s_addr = htonl(INADDR_LOOPBACK);
  if (::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_IF, &lo, sizeof lo) < 0) return fail("multicast interface");
  const unsigned char loop = 1, ttl = 0;  // this machine only
  ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof loop);
  ::setsockopt(fd, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
  const int rcvbuf = 1 << 20;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in group{};
  group.sin_family = AF_INET;
  group.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, kGroup, &group.sin_addr);
  std::random_device rd;
  const uint32_t self = (static_cast<uint32_t>(rd()) << 1) | 1u;
  return std::make_unique<UdpPort>(fd, group, self, name);
}

std::unique_ptr<CanPort> open_can_port(const std::string& spec, std::string& err) {
  if (spec.rfind("udp:", 0) == 0) {
    try {
      return open_udp_bus(std::stoi(spec.substr(4)), err);
    } catch (const std::exception&) {
      err = spec + ": expected udp:PORT";
      return nullptr;
    }
  }
  return open_socketcan(spec, err);
}

}  // namespace flight::can
