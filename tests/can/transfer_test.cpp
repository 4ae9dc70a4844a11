// The transport layer: identifiers, tail bytes, splitting and reassembly, and every way a
// transfer can go wrong on a real bus (lost frame, repeated frame, another node's frames in
// between, corruption, a node that stops mid-transfer).
#include <gtest/gtest.h>

#include "flight/can/bus_load.hpp"
#include "flight/can/crc16.hpp"
#include "flight/can/memory_bus.hpp"
#include "flight/can/transfer.hpp"
#include "flight/can/udp_bus.hpp"

#include <unistd.h>

using namespace flight::can;
namespace dc = flight::can::dronecan;

namespace {
std::vector<CanFrame> status_frames(uint8_t node, uint8_t tid, uint8_t esc_index) {
  dc::EscStatus s;
  s.rpm = 1000 + esc_index;
  s.esc_index = esc_index;
  s.voltage_v = 16;
  uint8_t p[dc::kEscStatus.max_payload];
  const size_t len = dc::encode(s, p);
  CanFrame f[kMaxFramesPerTransfer];
  const size_t n = encode_transfer(16, dc::kEscStatus, node, tid, p, len, f);
  return {f, f + n};
}
constexpr int64_t kMs = 1'000'000;
}  // namespace

TEST(Transfer, IdentifierFields) {
  const uint32_t id = make_message_id(5, 1030, 100);
  EXPECT_EQ(id, (5u << 24) | (1030u << 8) | 100u);
  EXPECT_LT(id, 1u << 29);
  const MessageId m = parse_id(id);
  EXPECT_EQ(m.priority, 5);
  EXPECT_EQ(m.type_id, 1030);
  EXPECT_EQ(m.source, 100);
  EXPECT_FALSE(m.service);
}

TEST(Transfer, SingleFrameTailByte) {
  const uint8_t p[7] = {1, 2, 3, 4, 5, 6, 7};
  CanFrame f[kMaxFramesPerTransfer];
  ASSERT_EQ(encode_transfer(8, dc::kRawCommand, 100, 33, p, 7, f), 1u);
  EXPECT_EQ(f[0].len, 8);
  EXPECT_EQ(f[0].data[7], kTailStart | kTailEnd | 1);  // transfer ID 33 mod 32
}

TEST(Transfer, MultiFrameLayout) {
  const auto f = status_frames(20, 7, 0);
  ASSERT_EQ(f.size(), 3u);  // 2 CRC + 14 payload = 16 bytes in 7 + 7 + 2
  EXPECT_EQ(f[0].len, 8);
  EXPECT_EQ(f[1].len, 8);
  EXPECT_EQ(f[2].len, 3);
  EXPECT_EQ(f[0].data[7], kTailStart | 7);
  EXPECT_EQ(f[1].data[7], kTailToggle | 7);
  EXPECT_EQ(f[2].data[2], kTailEnd | 7);
  uint8_t payload[14];
  std::copy(f[0].data.begin() + 2, f[0].data.begin() + 7, payload);
  std::copy(f[1].data.begin(), f[1].data.begin() + 7, payload + 5);
  std::copy(f[2].data.begin(), f[2].data.begin() + 2, payload + 12);
  EXPECT_EQ(f[0].data[0] | (f[0].data[1] << 8), transfer_crc(dc::kEscStatus.signature, payload, 14));
}

TEST(Reassembler, InterleavedTransfersFromSeveralNodes) {
  Reassembler r({dc::kEscStatus});
  std::vector<std::vector<CanFrame>> t;
  for (uint8_t i = 0; i < 4; ++i) t.push_back(status_frames(static_cast<uint8_t>(20 + i), i, i));
  int done = 0;
  for (size_t k = 0; k < 3; ++k) {
    for (int i = 3; i >= 0; --i) {
      Transfer out;
      if (r.accept(t[i][k], 0, out)) {
        ++done;
        dc::EscStatus s;
        ASSERT_TRUE(dc::decode(out.payload, out.len, s));
        EXPECT_EQ(out.source, 20 + s.esc_index);
        EXPECT_EQ(s.rpm, 1000 + s.esc_index);
      }
    }
  }
  EXPECT_EQ(done, 4);
  EXPECT_EQ(r.counters().dropped(), 0u);
}

TEST(Reassembler, LostMiddleFrameIsAToggleError) {
  Reassembler r({dc::kEscStatus});
  const auto f = status_frames(20, 1, 0);
  Transfer out;
  EXPECT_FALSE(r.accept(f[0], 0, out));
  EXPECT_FALSE(r.accept(f[2], 0, out));
  EXPECT_EQ(r.counters().bad_toggle, 1u);
  // The next transfer goes through.
  const auto g = status_frames(20, 2, 0);
  bool ok = false;
  for (const auto& x : g) ok = r.accept(x, 0, out);
  EXPECT_TRUE(ok);
}

TEST(Reassembler, RepeatedFrameIsDropped) {
  Reassembler r({dc::kEscStatus});
  const auto f = status_frames(20, 1, 0);
  Transfer out;
  r.accept(f[0], 0, out);
  r.accept(f[1], 0, out);
  EXPECT_FALSE(r.accept(f[1], 0, out));
  EXPECT_EQ(r.counters().bad_toggle, 1u);
}

TEST(Reassembler, WrongTransferIdAndMissingStart) {
  Reassembler r({dc::kEscStatus});
  const auto a = status_frames(20, 1, 0), b = status_frames(20, 2, 0);
  Transfer out;
  r.accept(a[0], 0, out);
  EXPECT_FALSE(r.accept(b[1], 0, out));
  EXPECT_EQ(r.counters().bad_transfer_id, 1u);
  EXPECT_FALSE(r.accept(b[2], 0, out));
  EXPECT_EQ(r.counters().missing_start, 1u);
}

TEST(Reassembler, CorruptedPayloadFailsTheCrc) {
  Reassembler r({dc::kEscStatus});
  auto f = status_frames(20, 1, 0);
  f[1].data[3] ^= 0x10;
  Transfer out;
  bool ok = false;
  for (const auto& x : f) ok = r.accept(x, 0, out);
  EXPECT_FALSE(ok);
  EXPECT_EQ(r.counters().bad_crc, 1u);
}

TEST(Reassembler, StalledTransferTimesOut) {
  Reassembler r({dc::kEscStatus}, 100 * kMs);
  const auto f = status_frames(20, 1, 0);
  Transfer out;
  r.accept(f[0], 0, out);
  r.accept(f[1], 50 * kMs, out);
  EXPECT_FALSE(r.accept(f[2], 200 * kMs, out));
  EXPECT_EQ(r.counters().timeouts, 1u);
}

TEST(Reassembler, InterruptedByANewStart) {
  Reassembler r({dc::kEscStatus});
  const auto a = status_frames(20, 1, 0), b = status_frames(20, 2, 0);
  Transfer out;
  r.accept(a[0], 0, out);
  bool ok = false;
  for (const auto& x : b) ok = r.accept(x, 0, out);
  EXPECT_TRUE(ok);
  EXPECT_EQ(r.counters().interrupted, 1u);
}

TEST(Reassembler, TooLongTransferIsCutOff) {
  Reassembler r({dc::kNodeStatus});  // at most 7 bytes
  std::vector<uint8_t> p(40, 0x55);
  CanFrame f[kMaxFramesPerTransfer];
  const size_t n = encode_transfer(24, dc::kNodeStatus, 9, 0, p.data(), p.size(), f);
  Transfer out;
  bool ok = false;
  for (size_t i = 0; i < n; ++i) ok = r.accept(f[i], 0, out) || ok;
  EXPECT_FALSE(ok);
  EXPECT_EQ(r.counters().too_long, 1u);
}

TEST(Reassembler, IgnoresWhatItDoesNotSubscribeTo) {
  Reassembler r({dc::kEscStatus});
  CanFrame sff;
  sff.extended = false;
  sff.len = 1;
  CanFrame service;
  service.id = make_message_id(0, 1, 1) | (1u << 7);
  service.len = 1;
  service.data[0] = kTailStart | kTailEnd;
  CanFrame empty;
  empty.id = make_message_id(0, dc::kEscStatus.id, 1);
  empty.len = 0;
  Transfer out;
  EXPECT_FALSE(r.accept(sff, 0, out));
  EXPECT_FALSE(r.accept(service, 0, out));
  EXPECT_FALSE(r.accept(empty, 0, out));
  const auto raw = status_frames(20, 0, 0);
  Reassembler only_raw({dc::kRawCommand});
  EXPECT_FALSE(only_raw.accept(raw[0], 0, out));
  EXPECT_EQ(r.counters().ignored, 2u);
  EXPECT_EQ(r.counters().malformed, 1u);
  EXPECT_EQ(only_raw.counters().ignored, 1u);
}

TEST(MemoryBus, OthersReceiveSenderDoesNotAndOverrunsCount) {
  MemoryBus bus(4);
  auto a = bus.open_port("a"), b = bus.open_port("b");
  CanFrame f;
  f.len = 1;
  for (int i = 0; i < 6; ++i) {
    f.data[0] = static_cast<uint8_t>(i);
    ASSERT_TRUE(a->send(f));
  }
  CanFrame g;
  EXPECT_EQ(a->receive(g, 0), 0);
  ASSERT_EQ(b->receive(g, 10), 1);
  EXPECT_EQ(g.data[0], 2);  // the two oldest were overrun
  EXPECT_EQ(b->counters().overruns, 2u);
  EXPECT_EQ(bus.tap().size(), 6u);
}

TEST(BusLoad, FrameLengthsOnTheWire) {
  CanFrame f;
  f.id = make_message_id(8, 1030, 100);
  f.len = 8;
  EXPECT_EQ(frame_bits_unstuffed(f), 131);
  EXPECT_EQ(frame_bits_worst_case(f), 160);
  for (uint8_t v : {uint8_t{0x00}, uint8_t{0xFF}, uint8_t{0x55}, uint8_t{0x0F}}) {
    f.data.fill(v);
    const int bits = frame_bits_on_wire(f);
    EXPECT_GE(bits, 131);
    EXPECT_LE(bits, 160);
  }
  f.data.fill(0x00);
  const int zeros = frame_bits_on_wire(f);
  f.data.fill(0x55);
  EXPECT_GT(zeros, frame_bits_on_wire(f) + 10);  // 64 zero bits carry ~12 stuff bits; 0101.. none
}

TEST(UdpBus, FramesCrossBetweenPortsAndNotBackToTheSender) {
  std::string err;
  const int port = 30000 + getpid() % 20000;
  auto a = open_can_port("udp:" + std::to_string(port), err);
  ASSERT_TRUE(a) << err;
  auto b = open_udp_bus(port, err), c = open_udp_bus(port, err);
  ASSERT_TRUE(b && c) << err;
  CanFrame f;
  f.id = make_message_id(8, 1030, 100);
  f.len = 8;
  f.data = {1, 2, 3, 4, 5, 6, 7, 0xC0};
  ASSERT_TRUE(a->send(f, &err)) << err;
  for (auto* p : {b.get(), c.get()}) {
    CanFrame g;
    ASSERT_EQ(p->receive(g, 1000), 1);
    EXPECT_EQ(g.id, f.id);
    EXPECT_EQ(g.data, f.data);
    EXPECT_TRUE(g.extended);
  }
  CanFrame g;
  EXPECT_EQ(a->receive(g, 50), 0);
  EXPECT_FALSE(open_can_port("udp:80", err));
  EXPECT_FALSE(open_can_port("udp:x", err));
}
