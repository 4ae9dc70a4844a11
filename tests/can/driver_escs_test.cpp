// flight-motors' driver against the simulated ESCs on an in-memory bus: what reaches the
// motors for good, bad and absent commands, and what comes back as feedback.
#include <cmath>

#include <gtest/gtest.h>

#include "flight/can/memory_bus.hpp"
#include "motor_driver.hpp"
#include "simulated_escs.hpp"

using namespace flight;
namespace dc = can::dronecan;

namespace {
constexpr int64_t kMs = 1'000'000;

struct Rig {
  can::MemoryBus bus;
  std::unique_ptr<can::CanPort> driver_port = bus.open_port("driver"), esc_port = bus.open_port("escs");
  motors::MotorDriver driver{motors::MotorDriverConfig{}, *driver_port, 0};
  sim::SimulatedEscs escs{sim::SimulatedEscConfig{}, *esc_port, 0};
  std::array<double, sim::kMaxEscs> rotor{};  // what the plant's rotors do: follow the command at once

  // Moves every queued frame across, both ways, at time now.
  void pump(int64_t now) {
    can::CanFrame f;
    for (bool moved = true; moved;) {
      moved = false;
      while (esc_port->receive(f, 0) == 1) { escs.on_frame(f, now); moved = true; }
      while (driver_port->receive(f, 0) == 1) { driver.on_frame(f, now); moved = true; }
    }
  }
  void step(int64_t now) {
    driver.tick(now);
    pump(now);
    rotor = escs.commanded(now);
    escs.tick(now, rotor);
    pump(now);
  }
};

motors::MotorCommand armed(double w) {
  motors::MotorCommand c;
  c.armed = true;
  c.count = 4;
  c.rotor_speed_radps.fill(w);
  return c;
}
}  // namespace

TEST(DriverAndEscs, CommandReachesTheRotorsAndStatusComesBack) {
  Rig r;
  motors::MotorCommand c = armed(429.0);
  c.rotor_speed_radps[2] = 500.0;
  for (int k = 0; k < 50; ++k) {
    r.driver.on_command(c, k * 10 * kMs);
    r.step(k * 10 * kMs);
  }
  // One raw step is 900/8191 rad/s: the calibration's quantisation.
  EXPECT_NEAR(r.rotor[0], 429.0, 900.0 / 8191);
  EXPECT_NEAR(r.rotor[2], 500.0, 900.0 / 8191);
  EXPECT_TRUE(r.escs.armed(490 * kMs));
  const auto& e = r.driver.escs();
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(e[i].online) << i;
    EXPECT_EQ(e[i].node_id, 20 + i);
    // rpm is an integer on the wire: within 1 rpm.
    EXPECT_NEAR(e[i].rotor_speed_radps, r.rotor[i], 2 * M_PI / 60);
    EXPECT_NEAR(e[i].voltage_v, 16.0, 0.01);
    EXPECT_GT(e[i].current_a, 0.0);
  }
  EXPECT_EQ(r.driver.faults(), 0u);
  EXPECT_EQ(r.driver.reassembly().dropped(), 0u);
  EXPECT_EQ(r.escs.stats().raw_commands, 50u);
}

TEST(DriverAndEscs, DisarmedGivesZero) {
  Rig r;
  motors::MotorCommand c = armed(600.0);
  c.armed = false;
  r.driver.on_command(c, 0);
  r.step(0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.rotor[i], 0.0);
  EXPECT_FALSE(r.escs.armed(0));
  EXPECT_EQ(r.driver.stats().zero_commands_sent, 1u);
}

TEST(DriverAndEscs, CommandTimeoutStopsEveryMotorAndIsReported) {
  Rig r;
  r.driver.on_command(armed(450.0), 0);
  r.step(0);
  ASSERT_GT(r.rotor[0], 400.0);
  // flightd stops talking: after 100 ms the driver commands zero (before the ESCs' own 200 ms).
  r.step(90 * kMs);
  EXPECT_GT(r.rotor[0], 400.0);
  EXPECT_EQ(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
  r.step(110 * kMs);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.rotor[i], 0.0);
  EXPECT_NE(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
  EXPECT_NE(r.driver.take_fault_changes().find("no ActuatorCommand"), std::string::npos);
  EXPECT_EQ(r.driver.stats().timeouts, 1u);
  // Commands come back: the fault clears and the motors follow.
  r.driver.on_command(armed(450.0), 120 * kMs);
  r.step(120 * kMs);
  EXPECT_GT(r.rotor[0], 400.0);
  EXPECT_EQ(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
}

TEST(DriverAndEscs, NonFiniteAndOutOfRangeAreClampedAndCounted) {
  Rig r;
  motors::MotorCommand c = armed(400.0);
  c.rotor_speed_radps[0] = NAN;
  c.rotor_speed_radps[1] = 5000.0;
  c.rotor_speed_radps[2] = -30.0;
  c.rotor_speed_radps[3] = INFINITY;
  r.driver.on_command(c, 0);
  r.step(0);
  EXPECT_EQ(r.rotor[0], 0.0);
  EXPECT_NEAR(r.rotor[1], 900.0, 1e-9);
  EXPECT_EQ(r.rotor[2], 0.0);
  EXPECT_EQ(r.rotor[3], 0.0);
  EXPECT_EQ(r.driver.stats().non_finite, 2u);
  EXPECT_EQ(r.driver.stats().clamped, 2u);
}

TEST(DriverAndEscs, SilentEscIsReported) {
  can::MemoryBus bus;
  auto dp = bus.open_port("driver"), ep = bus.open_port("escs"), ep3 = bus.open_port("esc3");
  motors::MotorDriverConfig dcfg;
  dcfg.startup_grace_s = 0.5;
  motors::MotorDriver driver(dcfg, *dp, 0);
  sim::SimulatedEscConfig three;
  three.node_ids = {20, 21, 22};
  sim::SimulatedEscs escs(three, *ep, 0);
  // ESC 3 lives on its own node and stops at 1 s.
  sim::SimulatedEscConfig last;
  last.node_ids = {20, 21, 22, 23};
  sim::SimulatedEscs all(last, *ep3, 0);
  can::CanFrame f;
  std::string log;
  for (int64_t t = 0; t < 3000 * kMs; t += 10 * kMs) {
    driver.on_command(armed(400), t);
    driver.tick(t);
    std::array<double, sim::kMaxEscs> w{};
    w.fill(400);
    escs.tick(t, w);
    if (t < 1000 * kMs) all.tick(t, w);  // ESC 3's Status (and the others' twice: harmless)
    while (dp->receive(f, 0) == 1) driver.on_frame(f, t);
    while (ep->receive(f, 0) == 1) {}
    while (ep3->receive(f, 0) == 1) {}
    log += driver.take_fault_changes() + "\n";
    if (t == 900 * kMs) {
      EXPECT_EQ(driver.online_mask(), 0xFu);
    }
  }
  EXPECT_EQ(driver.online_mask(), 0x7u);
  EXPECT_NE(driver.faults() & motors::kFaultEscSilent, 0u);
  EXPECT_NE(log.find("ESC 3 (node 23) online"), std::string::npos) << log;
  EXPECT_NE(log.find("ESC 3 (node 23) silent"), std::string::npos) << log;
}

TEST(DriverAndEscs, GarbageOnTheBusChangesNothing) {
  Rig r;
  r.driver.on_command(armed(420.0), 0);
  r.step(0);
  const double before = r.rotor[1];
  // Someone else's frames: a RawCommand-looking frame with a bad toggle, a truncated ESC Status.
  auto junk = r.bus.open_port("junk");
  can::CanFrame f;
  f.id = can::make_message_id(0, dc::kRawCommand.id, 50);
  f.len = 8;
  f.data.fill(0xFF);
  f.data[7] = can::kTailStart | can::kTailEnd | can::kTailToggle;
  junk->send(f);
  f.id = can::make_message_id(0, dc::kEscStatus.id, 51);
  f.data[7] = can::kTailStart;
  junk->send(f);
  r.step(5 * kMs);
  EXPECT_EQ(r.rotor[1], before);
  EXPECT_GE(r.escs.reassembly().bad_toggle, 1u);
}
