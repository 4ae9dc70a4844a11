// A CAN bus between processes on one machine without a kernel CAN driver: every frame is a UDP
// datagram to a multicast group on the loopback interface, so every port on the same group
// receives it (like a bus) and skips its own (like a raw CAN socket). It carries the same frames
// as SocketCAN, so the driver and the simulated ESCs are the same code on both; it exists for
// machines whose kernel has no CAN, where flight-sitl --can udp:PORT flies through it.
// Frames can be lost like on any UDP socket whose reader falls behind; the reassembler counts it.
#pragma once
#include <memory>
#include <string>

#include "flight/can/bus.hpp"

namespace flight::can {

std::unique_ptr<CanPort> open_udp_bus(int port, std::string& err);

// "udp:PORT" opens the loopback bus on PORT; anything else is a SocketCAN interface name.
std::unique_ptr<CanPort> open_can_port(const std::string& spec, std::string& err);

}  // namespace flight::can
