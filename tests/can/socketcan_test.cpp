// The same programs on a real SocketCAN bus: needs a kernel with CAN and a vcan0 interface, so
// it runs inside the Linux guest of vm/run-can-vm.sh, not on the build machine.
#include <chrono>
#include <cstdio>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "flight/can/socketcan_bus.hpp"
#include "motor_driver.hpp"
#include "simulated_escs.hpp"

using namespace flight;

namespace {
const char* iface() {
  const char* e = std::getenv("FLIGHT_CAN_IF");
  return e ? e : "vcan0";
}
int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::unique_ptr<can::CanPort> open_or_fail() {
  std::string err;
  auto p = can::open_socketcan(iface(), err);
  EXPECT_TRUE(p) << err;
  return p;
}
}  // namespace

TEST(SocketCan, MissingInterfaceIsAClearError) {
  std::string err;
  EXPECT_FALSE(can::open_socketcan("nosuch0", err));
  EXPECT_NE(err.find("nosuch0"), std::string::npos) << err;
  EXPECT_FALSE(can::open_socketcan("a-name-longer-than-ifnamsiz", err));
}

TEST(SocketCan, FramesCrossBetweenSocketsButNotBackToTheSender) {
  auto a = open_or_fail(), b = open_or_fail();
  ASSERT_TRUE(a && b);
  can::CanFrame f;
  f.id = can::make_message_id(5, 1030, 100);
  f.len = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0x11 * i);
  std::string err;
  ASSERT_TRUE(a->send(f, &err)) << err;
  can::CanFrame g;
  ASSERT_EQ(b->receive(g, 500, &err), 1) << err;
  EXPECT_TRUE(g.extended);
  EXPECT_EQ(g.id, f.id);
  EXPECT_EQ(g.len, 8);
  EXPECT_EQ(g.data, f.data);
  EXPECT_GT(g.stamp_ns, 0);
  EXPECT_EQ(a->receive(g, 50, &err), 0);
  can::CanFrame sff;
  sff.extended = false;
  sff.id = 0x123;
  sff.len = 2;
  ASSERT_TRUE(a->send(sff, &err));
  ASSERT_EQ(b->receive(g, 500, &err), 1);
  EXPECT_FALSE(g.extended);
  EXPECT_EQ(g.id, 0x123u);
}

// An unpaced burst overflows a slow reader's socket queue; the frames the kernel drops must be
// counted (SO_RXQ_OVFL), and what does arrive must arrive in order. The kernel stamps its drop
// count on the next frame it does queue, so a marker frame follows the burst once the reader
// has emptied its queue.
TEST(SocketCan, BurstIsDeliveredInOrderAndEveryLossIsCounted) {
  auto a = open_or_fail(), b = open_or_fail();
  ASSERT_TRUE(a && b);
  constexpr int kFrames = 5000;
  int retries = 0;
  for (int i = 0; i < kFrames; ++i) {
    can::CanFrame f;
    f.id = can::make_message_id(8, 1030, 100);
    f.len = 8;
    f.data[0] = static_cast<uint8_t>(i);
    f.data[1] = static_cast<uint8_t>(i >> 8);
    while (!a->send(f)) {  // ENOBUFS: the interface queue is full; a real driver backs off too
      ++retries;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }
  std::vector<int> got;
  can::CanFrame g;
  while (b->receive(g, 200) == 1) got.push_back(g.data[0] | (g.data[1] << 8));
  can::CanFrame marker;
  marker.id = can::make_message_id(8, 341, 100);
  marker.len = 1;
  ASSERT_TRUE(a->send(marker));
  ASSERT_EQ(b->receive(g, 1000), 1);
  ASSERT_EQ(g.id, marker.id);
  const auto lost = b->counters().overruns;
  EXPECT_EQ(got.size() + lost, static_cast<size_t>(kFrames)) << retries << " send retries";
  EXPECT_GT(got.size(), 0u);
  for (size_t i = 1; i < got.size(); ++i) ASSERT_GT(got[i], got[i - 1]) << i;
  std::printf("burst of %d: %zu received, %llu dropped by the kernel (socket queue full)\n", kFrames, got.size(),
              static_cast<unsigned long long>(lost));
}

// Paced like a control loop, nothing is lost.
TEST(SocketCan, PacedStreamArrivesComplete) {
  auto a = open_or_fail(), b = open_or_fail();
  ASSERT_TRUE(a && b);
  constexpr int kFrames = 2000;
  std::vector<int> got;
  std::thread reader([&] {
    can::CanFrame g;
    while (static_cast<int>(got.size()) < kFrames && b->receive(g, 1000) == 1) got.push_back(g.data[0] | (g.data[1] << 8));
  });
  for (int i = 0; i < kFrames; ++i) {
    can::CanFrame f;
    f.id = can::make_message_id(8, 1030, 100);
    f.len = 8;
    f.data[0] = static_cast<uint8_t>(i);
    f.data[1] = static_cast<uint8_t>(i >> 8);
    ASSERT_TRUE(a->send(f));
    if (i % 16 == 15) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  reader.join();
  ASSERT_EQ(static_cast<int>(got.size()), kFrames) << b->counters().overruns << " dropped";
  for (int i = 0; i < kFrames; ++i) ASSERT_EQ(got[i], i);
}

TEST(SocketCan, DriverAndSimulatedEscsThroughTheKernel) {
  auto dp = open_or_fail(), ep = open_or_fail();
  ASSERT_TRUE(dp && ep);
  const int64_t t0 = now_ns();
  motors::MotorDriver driver(motors::MotorDriverConfig{}, *dp, t0);
  sim::SimulatedEscs escs(sim::SimulatedEscConfig{}, *ep, t0);
  motors::MotorCommand c;
  c.armed = true;
  c.count = 4;
  c.rotor_speed_radps = {300, 400, 500, 600};
  std::array<double, sim::kMaxEscs> rotor{};
  can::CanFrame f;
  for (int k = 0; k < 100; ++k) {
    const int64_t t = now_ns();
    driver.on_command(c, t);
    driver.tick(t);
    while (ep->receive(f, 1) == 1) escs.on_frame(f, f.stamp_ns);
    rotor = escs.commanded(now_ns());
    escs.tick(now_ns(), rotor);
    while (dp->receive(f, 1) == 1) driver.on_frame(f, f.stamp_ns);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(rotor[i], c.rotor_speed_radps[i], 900.0 / 8191) << i;
    EXPECT_NEAR(driver.escs()[i].rotor_speed_radps, rotor[i], 2 * M_PI / 60) << i;
    EXPECT_TRUE(driver.escs()[i].online) << i;
  }
  EXPECT_EQ(driver.reassembly().dropped(), 0u);
  EXPECT_EQ(escs.reassembly().dropped(), 0u);
  EXPECT_EQ(escs.stats().raw_commands, driver.stats().raw_commands_sent + driver.stats().zero_commands_sent);
}
