// Where frames go: a port on a CAN bus. SocketCAN (socketcan_bus.hpp) is the real one; the
// in-memory bus (memory_bus.hpp) lets the driver and the simulated ESCs meet in a unit test.
// Like a raw SocketCAN socket, a port does not receive the frames it sent itself.
#pragma once
#include <cstdint>
#include <string>

#include "flight/can/frame.hpp"

namespace flight::can {

struct PortCounters {
  uint64_t sent = 0;
  uint64_t send_errors = 0;   // the kernel's or the bus's transmit queue was full, or the bus is down
  uint64_t received = 0;
  uint64_t overruns = 0;      // frames lost because this port did not read fast enough
};

class CanPort {
 public:
  virtual ~CanPort() = default;
  // False when the frame was not queued for transmission; *err says why.
  virtual bool send(const CanFrame& f, std::string* err = nullptr) = 0;
  // 1: a frame was read into f (stamped); 0: nothing within timeout_ms; -1: the port failed (*err).
  virtual int receive(CanFrame& f, int timeout_ms, std::string* err = nullptr) = 0;
  virtual PortCounters counters() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace flight::can
