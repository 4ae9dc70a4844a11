// The DroneCAN transport over classic CAN: a message transfer's 29-bit identifier, the tail byte
// that ends every frame, splitting a payload into frames and reassembling frames into payloads.
//
// Identifier (message frames): priority (5 bits) | data type ID (16) | service-not-message (1,
// zero) | source node ID (7). Tail byte: start of transfer, end of transfer, toggle, transfer ID
// (5 bits). A payload of up to 7 bytes is one frame; a longer one starts with its transfer CRC
// (crc16.hpp, least significant byte first) and continues in 7-byte pieces, the toggle
// alternating from 0 in the first frame.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "flight/can/frame.hpp"
#include "flight/can/messages.hpp"

namespace flight::can {

struct MessageId {
  uint8_t priority = 16;   // 0 highest .. 31 lowest
  uint16_t type_id = 0;
  uint8_t source = 0;      // node ID 1..127 (0 is anonymous)
  bool service = false;
};

uint32_t make_message_id(uint8_t priority, uint16_t type_id, uint8_t source);
MessageId parse_id(uint32_t id);

inline constexpr uint8_t kTailStart = 0x80, kTailEnd = 0x40, kTailToggle = 0x20, kTailTransferIdMask = 0x1F;

// A multi-frame transfer is never larger than this here (RawCommand with 20 ESCs is 35 bytes);
// an encoder refuses bigger payloads rather than send what no reassembler would accept.
inline constexpr size_t kMaxTransferPayload = 256;
inline constexpr size_t kMaxFramesPerTransfer = (kMaxTransferPayload + 2 + 6) / 7;

// Splits one transfer into frames. Returns the number of frames written to out (which holds
// kMaxFramesPerTransfer), or 0 when the payload is too long.
size_t encode_transfer(uint8_t priority, const dronecan::DataType& type, uint8_t source, uint8_t transfer_id,
                       const uint8_t* payload, size_t len, CanFrame* out);

// One publisher's transfer ID per data type: it increments (mod 32) with each transfer, which
// is how receivers tell a new transfer from a repeated frame.
class TransferIdCounter {
 public:
  uint8_t next() { const uint8_t t = tid_; tid_ = static_cast<uint8_t>((tid_ + 1) & kTailTransferIdMask); return t; }

 private:
  uint8_t tid_ = 0;
};

struct Transfer {
  uint16_t type_id = 0;
  uint8_t source = 0;
  uint8_t priority = 0;
  uint8_t transfer_id = 0;
  int64_t stamp_ns = 0;        // reception time of the first frame
  const uint8_t* payload = nullptr;  // valid until the next call to accept()
  size_t len = 0;
};

struct ReassemblyCounters {
  uint64_t frames = 0;
  uint64_t transfers = 0;
  uint64_t ignored = 0;          // not extended, a service frame, or a type nobody subscribed to
  uint64_t malformed = 0;        // empty frame, or a start/middle frame shorter than 8 bytes
  uint64_t missing_start = 0;    // a continuation with no transfer in progress
  uint64_t interrupted = 0;      // a new start while the previous transfer was incomplete
  uint64_t bad_toggle = 0;
  uint64_t bad_transfer_id = 0;  // a continuation of another transfer than the one in progress
  uint64_t bad_crc = 0;
  uint64_t timeouts = 0;         // the next frame came later than the transfer timeout
  uint64_t too_long = 0;
  uint64_t dropped() const {
    return malformed + missing_start + interrupted + bad_toggle + bad_transfer_id + bad_crc + timeouts + too_long;
  }
};

// Reassembles the transfers of the subscribed data types from any mix of source nodes. Every
// (type, source) pair has its own session with a buffer sized when the reassembler is built, so
// accept() never allocates and memory does not grow with what arrives. A transfer that goes
// wrong is dropped whole and counted; the next start frame begins afresh.
class Reassembler {
 public:
  explicit Reassembler(std::vector<dronecan::DataType> subscriptions, int64_t timeout_ns = 2'000'000'000);
  // True when f completes a transfer; t then describes it.
  bool accept(const CanFrame& f, int64_t now_ns, Transfer& t);
  const ReassemblyCounters& counters() const { return counters_; }

 private:
  struct Session {
    bool active = false;
    uint8_t transfer_id = 0;
    bool toggle = false;       // expected in the next frame
    uint16_t crc = 0;
    int64_t first_ns = 0, last_ns = 0;
    size_t len = 0;
  };
  std::vector<dronecan::DataType> subs_;
  std::vector<Session> sessions_;    // subs_.size() * 128
  std::vector<uint8_t> buffers_;     // one max-payload buffer per session
  std::vector<size_t> buffer_offset_;
  int64_t timeout_ns_;
  ReassemblyCounters counters_;
};

}  // namespace flight::can
