// flight-motors' driver against the simulated ESCs on an in-memory bus: what reaches the
// motors for good, bad and absent commands, and what comes back as feedback.
#include <cmath>

#include <gtest/gtest.h>

#include "flight/can/memory_bus.hpp"
#include "motor_driver.hpp"
#include "raw_command_steps.hpp"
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

// Lockstep through CAN: one RawCommand per step, none for a repeated step, no zero stream, and
// the simulated ESCs' side pairing the (k+1)-th transfer with step k.
namespace {
struct LockstepRig {
  can::MemoryBus bus;
  std::unique_ptr<can::CanPort> driver_port = bus.open_port("driver"), esc_port = bus.open_port("escs");
  motors::MotorDriver driver{[] {
                               motors::MotorDriverConfig c;
                               c.lockstep = true;
                               return c;
                             }(),
                             *driver_port, 0};
  sim::SimulatedEscs escs{sim::SimulatedEscConfig{}, *esc_port, 0};
  sim::RawCommandSteps steps;
  uint64_t node_status_from_driver = 0;

  // Frames from the driver to the ESCs, each RawCommand handed to the pairing as the simulator does.
  void pump(int64_t now) {
    can::CanFrame f;
    while (esc_port->receive(f, 0) == 1) {
      if (can::parse_id(f.id).type_id == dc::kNodeStatus.id) ++node_status_from_driver;
      sim::RawCommandTransfer t;
      if (escs.on_frame(f, now, &t)) steps.put(t);
    }
    while (driver_port->receive(f, 0) == 1) driver.on_frame(f, now);
  }
};
constexpr int64_t kStepNs = 4 * kMs;  // 250 Hz
}  // namespace

TEST(LockstepThroughCan, OneRawCommandPerStepAndNothingElse) {
  LockstepRig r;
  for (uint64_t k = 0; k < 100; ++k) {
    const int64_t t = static_cast<int64_t>(k) * kStepNs;
    EXPECT_TRUE(r.driver.on_step_command(armed(400.0 + static_cast<double>(k)), k, t));
    // The simulator sent the step again and flightd repeated its answer: nothing more goes out.
    EXPECT_FALSE(r.driver.on_step_command(armed(400.0 + static_cast<double>(k)), k, t));
    // However often the driver is ticked while the simulator waits, it sends no RawCommand.
    for (int i = 0; i < 20; ++i) r.driver.tick(t);
    r.pump(t);
    sim::RawCommandTransfer got;
    std::string why;
    ASSERT_EQ(r.steps.take(k, std::chrono::milliseconds(0), got, why), sim::RawCommandSteps::Result::ok) << why;
    EXPECT_EQ(got.transfer_id, k % 32);  // the 5-bit ID wraps three times in 100 steps
    const auto cmd = armed(400.0 + static_cast<double>(k));
    const auto expected = sim::raw_for(r.escs.calibration(), true, cmd.rotor_speed_radps.data(), 4, 4);
    EXPECT_EQ(sim::compare_answer(got, expected, 4, k), "");
  }
  // Simulated time stands still: no timeout, no zero stream, however long the wall clock runs.
  for (int i = 0; i < 1000; ++i) r.driver.tick(99 * kStepNs);
  r.pump(99 * kStepNs);
  EXPECT_EQ(r.escs.stats().raw_commands, 100u);
  EXPECT_EQ(r.driver.stats().steps, 100u);
  EXPECT_EQ(r.driver.stats().repeated_steps, 100u);
  EXPECT_EQ(r.driver.stats().zero_commands_sent, 0u);
  EXPECT_EQ(r.driver.stats().timeouts, 0u);
  EXPECT_EQ(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
  // NodeStatus follows simulated time: at 0 s only, 0.4 s having passed.
  EXPECT_EQ(r.node_status_from_driver, 1u);
}

TEST(LockstepThroughCan, NodeStatusAndTheCommandTimeoutFollowSimulatedTime) {
  LockstepRig r;
  uint64_t k = 0;
  for (int64_t t = 0; t <= 2500 * kMs; t += kStepNs, ++k) {
    r.driver.on_step_command(armed(400.0), k, t);
    r.driver.tick(t);
    r.pump(t);
  }
  EXPECT_EQ(r.node_status_from_driver, 3u);  // 0, 1 and 2 s
  EXPECT_EQ(r.driver.stats().timeouts, 0u);
  // A gap of 0.2 s of simulated time between two commands (steps flightd never answered) is the
  // command timeout's fault, until a command comes in time again.
  const int64_t t = 2500 * kMs + 200 * kMs;
  r.driver.on_step_command(armed(400.0), k + 50, t);
  EXPECT_EQ(r.driver.stats().timeouts, 1u);
  EXPECT_EQ(r.driver.stats().skipped_steps, 50u);
  EXPECT_NE(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
  EXPECT_NE(r.driver.take_fault_changes().find("no ActuatorCommand"), std::string::npos);
  r.driver.on_step_command(armed(400.0), k + 51, t + kStepNs);
  EXPECT_EQ(r.driver.faults() & motors::kFaultCommandTimeout, 0u);
}

TEST(LockstepThroughCan, ALostTransferBreaksThePairing) {
  sim::RawCommandSteps steps;
  sim::RawCommandTransfer t;
  t.source = 100;
  std::string why;
  for (uint8_t k = 0; k < 5; ++k) {
    t.transfer_id = k;
    steps.put(t);
    ASSERT_EQ(steps.take(k, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::ok) << why;
  }
  // Nothing for step 5 yet: the loop waits (and sends the step again), it does not fail.
  EXPECT_EQ(steps.take(5, std::chrono::milliseconds(1), t, why), sim::RawCommandSteps::Result::timeout);
  t.transfer_id = 6;  // transfer ID 5 never came
  steps.put(t);
  ASSERT_EQ(steps.take(5, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::broken);
  EXPECT_NE(why.find("transfer ID 6 arrived where 5"), std::string::npos) << why;
  EXPECT_NE(why.find("lost"), std::string::npos) << why;
  // Broken for good: a later transfer does not mend it.
  t.transfer_id = 7;
  steps.put(t);
  EXPECT_EQ(steps.take(5, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::broken);
}

TEST(LockstepThroughCan, OutOfTurnForeignAndWrongTransfersBreakThePairing) {
  std::string why;
  sim::RawCommandTransfer t;
  t.source = 100;
  {
    // Two transfers before step 1 was published: the second answers no step.
    sim::RawCommandSteps steps;
    t.transfer_id = 0;
    steps.put(t);
    t.transfer_id = 1;
    steps.put(t);
    EXPECT_EQ(steps.take(0, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::broken);
    EXPECT_NE(why.find("out of turn"), std::string::npos) << why;
  }
  {
    // A second node sending RawCommand.
    sim::RawCommandSteps steps;
    t.transfer_id = 0;
    steps.put(t);
    ASSERT_EQ(steps.take(0, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::ok);
    t.source = 101;
    t.transfer_id = 1;
    steps.put(t);
    EXPECT_EQ(steps.take(1, std::chrono::milliseconds(0), t, why), sim::RawCommandSteps::Result::broken);
    EXPECT_NE(why.find("node 101"), std::string::npos) << why;
  }
  // Values that are not the step's command (another step's answer, say).
  const auto cal = can::EscCalibration::linear(900.0);
  const std::array<double, 4> w{400, 410, 420, 430};
  sim::RawCommandTransfer got;
  got.raw = sim::raw_for(cal, true, w.data(), 4, 4);
  EXPECT_EQ(sim::compare_answer(got, sim::raw_for(cal, true, w.data(), 4, 4), 4, 7), "");
  const std::array<double, 4> other{400, 410, 425, 430};
  why = sim::compare_answer(got, sim::raw_for(cal, true, other.data(), 4, 4), 4, 7);
  EXPECT_NE(why.find("ESC 2"), std::string::npos) << why;
  EXPECT_NE(why.find("does not answer step 7"), std::string::npos) << why;
  // flight-motors' rules for a disarmed or non-finite command: 0.
  const std::array<double, 4> bad{NAN, 2000, -5, 400};
  const auto raw = sim::raw_for(cal, true, bad.data(), 4, 4);
  EXPECT_EQ(raw[0], 0);
  EXPECT_EQ(raw[1], 8191);
  EXPECT_EQ(raw[2], 0);
  EXPECT_EQ(sim::raw_for(cal, false, w.data(), 4, 4)[3], 0);
}
