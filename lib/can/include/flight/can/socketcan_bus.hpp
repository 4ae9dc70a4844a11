// A raw SocketCAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface: can0 on a vehicle,
// vcan0 in the tests. Error frames and remote frames are skipped on receive.
#pragma once
#include <memory>
#include <string>

#include "flight/can/bus.hpp"

namespace flight::can {

// nullptr and *err when the kernel has no CAN (EAFNOSUPPORT), the interface does not exist or
// is down. "mem:NAME" is not handled here: see open_port() in the services.
std::unique_ptr<CanPort> open_socketcan(const std::string& interface, std::string& err);

}  // namespace flight::can
