// DroneCAN serialisation: expected bytes worked out by hand from the specification's rules
// (little-endian bytes, last partial byte shifted up, bit stream filled from each byte's most
// significant bit), the textbook CRC check value, and binary16 reference encodings.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "flight/can/bit_codec.hpp"
#include "flight/can/crc16.hpp"
#include "flight/can/messages.hpp"

using namespace flight::can;
namespace dc = flight::can::dronecan;

TEST(BitCodec, TwelveBitValueFollowsTheSpecLayout) {
  uint8_t b[2];
  BitWriter w(b, 2);
  ASSERT_TRUE(w.put_unsigned(0x123, 12));
  EXPECT_EQ(b[0], 0x23);
  EXPECT_EQ(b[1], 0x10);  // 0x01 shifted up by 4
  BitReader r(b, 2);
  uint64_t v = 0;
  ASSERT_TRUE(r.get_unsigned(12, v));
  EXPECT_EQ(v, 0x123u);
}

TEST(BitCodec, RawCommandBytesMatchAHandEncoding) {
  dc::RawCommand m;
  m.count = 4;
  m.cmd = {8191, -1, 0, 0};
  uint8_t b[dc::kRawCommand.max_payload];
  ASSERT_EQ(dc::encode(m, b), 7u);  // 56 bits: four ESCs in one frame
  const uint8_t expected[7] = {0xFF, 0x7F, 0xFF, 0xF0, 0x00, 0x00, 0x00};
  EXPECT_EQ(0, std::memcmp(b, expected, 7));
  dc::RawCommand d;
  ASSERT_TRUE(dc::decode(b, 7, d));
  ASSERT_EQ(d.count, 4);
  EXPECT_EQ(d.cmd[0], 8191);
  EXPECT_EQ(d.cmd[1], -1);
  EXPECT_EQ(d.cmd[2], 0);
}

TEST(BitCodec, RawCommandTailArrayCountsFromTheLength) {
  for (int n = 1; n <= 20; ++n) {
    dc::RawCommand m;
    m.count = static_cast<uint8_t>(n);
    for (int i = 0; i < n; ++i) m.cmd[i] = static_cast<int16_t>(i * 797 - 8000);
    uint8_t b[dc::kRawCommand.max_payload];
    const size_t len = dc::encode(m, b);
    EXPECT_EQ(len, static_cast<size_t>((14 * n + 7) / 8));
    dc::RawCommand d;
    ASSERT_TRUE(dc::decode(b, len, d));
    ASSERT_EQ(d.count, n);
    for (int i = 0; i < n; ++i) EXPECT_EQ(d.cmd[i], m.cmd[i]) << n << " " << i;
  }
  dc::RawCommand too_many;
  too_many.count = 21;
  uint8_t b[dc::kRawCommand.max_payload];
  EXPECT_EQ(dc::encode(too_many, b), 0u);
}

TEST(BitCodec, ReaderRefusesToRunPastTheEnd) {
  const uint8_t b[2] = {0xAB, 0xCD};
  BitReader r(b, 2);
  uint64_t v = 0;
  EXPECT_TRUE(r.get_unsigned(10, v));
  EXPECT_FALSE(r.get_unsigned(7, v));
  EXPECT_TRUE(r.get_unsigned(6, v));
}

TEST(Crc16, CcittFalseCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16_ccitt_false(0xFFFF, reinterpret_cast<const uint8_t*>(s), 9), 0x29B1);
}

TEST(Crc16, SignatureSeedsTheTransferCrc) {
  const uint8_t p[3] = {1, 2, 3};
  EXPECT_NE(transfer_crc(dc::kEscStatus.signature, p, 3), transfer_crc(dc::kRawCommand.signature, p, 3));
  uint8_t seq[11];
  for (int i = 0; i < 8; ++i) seq[i] = static_cast<uint8_t>(dc::kEscStatus.signature >> (8 * i));
  std::memcpy(seq + 8, p, 3);
  EXPECT_EQ(transfer_crc(dc::kEscStatus.signature, p, 3), crc16_ccitt_false(0xFFFF, seq, 11));
}

TEST(Float16, ReferenceEncodings) {
  EXPECT_EQ(float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(float_to_half(-2.0f), 0xC000);
  EXPECT_EQ(float_to_half(65504.0f), 0x7BFF);
  EXPECT_EQ(float_to_half(1e6f), 0x7C00);
  EXPECT_EQ(float_to_half(0.1f), 0x2E66);
  EXPECT_EQ(float_to_half(5.9604645e-8f), 0x0001);  // smallest subnormal
  EXPECT_EQ(float_to_half(0.0f), 0x0000);
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(NAN))));
  EXPECT_EQ(half_to_float(0x3555), 0.333251953125f);
}

TEST(Float16, EveryHalfRoundTrips) {
  for (uint32_t h = 0; h < 0x10000; ++h) {
    const float f = half_to_float(static_cast<uint16_t>(h));
    if (std::isnan(f)) continue;
    EXPECT_EQ(float_to_half(f), h) << std::hex << h;
  }
}

TEST(Messages, EscStatusRoundTripsAndIs110Bits) {
  dc::EscStatus s;
  s.error_count = 0xDEADBEEF;
  s.voltage_v = 15.875f;
  s.current_a = 3.25f;
  s.temperature_k = 310.0f;
  s.rpm = -100000;
  s.power_rating_pct = 99;
  s.esc_index = 3;
  uint8_t b[dc::kEscStatus.max_payload];
  ASSERT_EQ(dc::encode(s, b), 14u);
  EXPECT_EQ(b[13] & 0x03, 0);  // 110 bits: the last two are padding
  dc::EscStatus d;
  ASSERT_TRUE(dc::decode(b, 14, d));
  EXPECT_EQ(d.error_count, s.error_count);
  EXPECT_EQ(d.voltage_v, s.voltage_v);
  EXPECT_EQ(d.current_a, s.current_a);
  EXPECT_EQ(d.temperature_k, s.temperature_k);
  EXPECT_EQ(d.rpm, s.rpm);
  EXPECT_EQ(d.power_rating_pct, 99);
  EXPECT_EQ(d.esc_index, 3);
  EXPECT_FALSE(dc::decode(b, 13, d));
}

TEST(Messages, NodeStatusRoundTrips) {
  dc::NodeStatus s;
  s.uptime_s = 123456;
  s.health = dc::Health::warning;
  s.mode = dc::Mode::maintenance;
  s.sub_mode = 5;
  s.vendor_status = 0xBEEF;
  uint8_t b[dc::kNodeStatus.max_payload];
  ASSERT_EQ(dc::encode(s, b), 7u);
  // uptime is a whole number of bytes, so little-endian; health 01, mode 010, sub_mode 101.
  EXPECT_EQ(b[0], 0x40);
  EXPECT_EQ(b[1], 0xE2);
  EXPECT_EQ(b[2], 0x01);
  EXPECT_EQ(b[4], 0b01010101);
  dc::NodeStatus d;
  ASSERT_TRUE(dc::decode(b, 7, d));
  EXPECT_EQ(d.uptime_s, s.uptime_s);
  EXPECT_EQ(d.health, s.health);
  EXPECT_EQ(d.mode, s.mode);
  EXPECT_EQ(d.sub_mode, 5);
  EXPECT_EQ(d.vendor_status, 0xBEEF);
}
