// The three DroneCAN message types flight-motors and the simulated ESCs exchange, with their
// data type IDs and signatures from the uavcan.* DSDL definitions.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

namespace flight::can::dronecan {

struct DataType {
  uint16_t id;
  uint64_t signature;
  size_t max_payload;  // bytes: what the reassembler accepts before it calls a transfer too long
};

// uavcan.equipment.esc.RawCommand: int14[<=20] cmd. The array is the last field, so it has no
// length prefix (tail array optimisation): four ESCs take 56 bits, one frame.
inline constexpr DataType kRawCommand{1030, 0x217F5C87D7EC951DULL, 35};
// uavcan.equipment.esc.Status: 110 bits, so always a multi-frame transfer (14 bytes + CRC).
inline constexpr DataType kEscStatus{1034, 0xA9AF28AEA2FBB254ULL, 14};
// uavcan.protocol.NodeStatus: 56 bits, one frame; every node sends it at 1 Hz or faster.
inline constexpr DataType kNodeStatus{341, 0x0F0868D0C1A7C6F1ULL, 7};

inline constexpr int kRawCommandMax = 8191;   // int14
inline constexpr int kRawCommandMin = -8192;
inline constexpr size_t kMaxEscs = 20;

struct RawCommand {
  uint8_t count = 0;
  std::array<int16_t, kMaxEscs> cmd{};
};

struct EscStatus {
  uint32_t error_count = 0;
  float voltage_v = 0;
  float current_a = 0;
  float temperature_k = 0;
  int32_t rpm = 0;               // int18
  uint8_t power_rating_pct = 0;  // uint7
  uint8_t esc_index = 0;         // uint5
};

enum class Health : uint8_t { ok = 0, warning = 1, error = 2, critical = 3 };
enum class Mode : uint8_t { operational = 0, initialization = 1, maintenance = 2, software_update = 3, offline = 7 };

struct NodeStatus {
  uint32_t uptime_s = 0;
  Health health = Health::ok;
  Mode mode = Mode::operational;
  uint8_t sub_mode = 0;              // uint3
  uint16_t vendor_status = 0;
};

// encode(): payload bytes written into buf (which holds max_payload bytes), 0 when the message
// cannot be represented (e.g. more than 20 commands). decode(): false when the payload is too
// short or, for Status, when a field is out of its type's range.
size_t encode(const RawCommand& m, uint8_t* buf);
bool decode(const uint8_t* payload, size_t len, RawCommand& m);
size_t encode(const EscStatus& m, uint8_t* buf);
bool decode(const uint8_t* payload, size_t len, EscStatus& m);
size_t encode(const NodeStatus& m, uint8_t* buf);
bool decode(const uint8_t* payload, size_t len, NodeStatus& m);

}  // namespace flight::can::dronecan
