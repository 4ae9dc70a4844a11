// The MCAP path of flight-fit: a synthetic flight written with the recorder's topics and types
// reads back sample for sample, and the diagnosis of the file names the effect. Written as real
// time writes it (each stream on its own jittered clock, no steps to pair), it is joined on time
// and diagnosed the same; with a long hole in its commands it is refused, saying why.
#include "mcap_source.hpp"

#include <cstring>
#include <filesystem>
#include <random>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "diagnose.hpp"
#include "flight/dds/topics.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/rec/mcap_writer.hpp"
#include "synthetic_flight.hpp"

namespace fm = flight::model;
namespace mf = flight::modelfit;
namespace msg = flight::msg;
namespace topic = flight::dds::topic;

namespace {

std::string temp_mcap(const char* name) {
  return (std::filesystem::temp_directory_path() / ("flight-fit-" + std::to_string(getpid()) + "-" + name + ".mcap")).string();
}

template <typename T, typename PubSub>
std::vector<uint8_t> encode(const T& m) {
  PubSub ps;
  auto* data = const_cast<T*>(&m);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(data)());
  ps.serialize(data, &payload);
  return {payload.data, payload.data + payload.length};
}

struct RealTimeOptions {
  double jitter_s = 0.0004;          // each message's stamp, uniformly within +- this
  double command_latency_s = 0.0002; // a command is stamped after the state it answers
  double drop_state = 0.02;          // share of states lost
  double hole_from_s = -1.0, hole_to_s = -1.0;  // no commands recorded in between
  uint64_t seed = 7;
};

// The log as flight-recorder writes a real-time flight: truth and motor feedback on the
// simulator's jittered clock, commands on flightd's (later, jittered again), steps that never
// pair (commands say step 0, as a controller running on its own timer does), the clock offset
// from zero, and some states lost.
std::string write_realtime_mcap(const mf::FlightLog& log, const std::string& path, const RealTimeOptions& o) {
  flight::rec::McapWriter w;
  if (auto e = w.open(path, {}); !e.empty()) return e;
  const uint16_t c_truth = w.add_channel(w.add_schema("flight::msg::PlantTruth", "omgidl", ""), topic::plant_truth, "cdr");
  const uint16_t c_cmd = w.add_channel(w.add_schema("flight::msg::ActuatorCommand", "omgidl", ""), topic::actuator_command, "cdr");
  const uint16_t c_fb = w.add_channel(w.add_schema("flight::msg::MotorFeedback", "omgidl", ""), topic::motor_feedback, "cdr");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> jitter(-o.jitter_s, o.jitter_s), u(0.0, 1.0);
  const double clock0 = 1234.5;  // a monotonic clock does not start at the flight
  auto ns = [&](double t) { return static_cast<uint64_t>(std::llround((clock0 + t) * 1e9)); };
  for (size_t k = 0; k < log.size(); ++k) {
    const uint64_t t_state = ns(log.t[k] + jitter(rng));
    const uint64_t t_cmd = ns(log.t[k] + o.command_latency_s + std::abs(jitter(rng)));
    auto put = [&](uint16_t ch, uint64_t t, const std::vector<uint8_t>& b) { return w.write(ch, t, t, b.data(), b.size()); };
    if (u(rng) >= o.drop_state) {
      msg::PlantTruth s;
      s.stamp_ns(t_state);
      s.step(1000 + k);
      s.landed(!log.airborne[k]);
      for (size_t i = 0; i < 3; ++i) {
        s.position_m()[i] = log.position[k][static_cast<int>(i)];
        s.velocity_mps()[i] = log.velocity[k][static_cast<int>(i)];
        s.angular_velocity_radps()[i] = log.omega[k][static_cast<int>(i)];
      }
      const auto& q = log.attitude[k];
      s.attitude_q({q.w(), q.x(), q.y(), q.z()});
      s.rotor_count(4);
      for (size_t i = 0; i < 8; ++i) s.rotor_speed_radps()[i] = log.speed[k][i];
      if (auto e = put(c_truth, t_state, encode<msg::PlantTruth, msg::PlantTruthPubSubType>(s)); !e.empty()) return e;
      msg::MotorFeedback f;
      f.stamp_ns(t_state);
      f.count(4);
      for (size_t i = 0; i < 8; ++i) f.rotor_speed_radps()[i] = log.speed[k][i];
      if (auto e = put(c_fb, t_state, encode<msg::MotorFeedback, msg::MotorFeedbackPubSubType>(f)); !e.empty()) return e;
    }
    if (log.t[k] >= o.hole_from_s && log.t[k] < o.hole_to_s) continue;
    msg::ActuatorCommand c;
    c.stamp_ns(t_cmd);
    c.step(0);
    c.armed(true);
    c.count(4);
    for (size_t i = 0; i < 8; ++i) c.rotor_speed_radps()[i] = log.command[k][i];
    if (auto e = put(c_cmd, t_cmd, encode<msg::ActuatorCommand, msg::ActuatorCommandPubSubType>(c)); !e.empty()) return e;
  }
  return w.close();
}

mf::FlightLog thrust_scale_flight() {
  fm::VehicleModel truth;
  truth.effects.thrust_scale = {true, 0.88};
  mf::test::SyntheticOptions so;
  so.duration_s = 30.0;
  return mf::test::synthetic_flight(truth, so);
}

}  // namespace

TEST(McapSource, RoundTripAndDiagnosis) {
  const auto log = thrust_scale_flight();
  const auto path = temp_mcap("lockstep");
  ASSERT_EQ(mf::write_mcap(log, path), "");
  mf::FlightLog back;
  mf::SourceReport report;
  ASSERT_EQ(mf::load_mcap(path, {}, back, report), "");
  std::filesystem::remove(path);
  EXPECT_EQ(report.join, "step");
  EXPECT_GT(report.fraction(), 0.99);
  EXPECT_EQ(back.rotors, 4);
  ASSERT_EQ(back.size(), log.size());
  ASSERT_TRUE(back.has_speed());
  for (size_t k = 0; k < log.size(); k += 97) {
    EXPECT_NEAR(back.t[k], log.t[k], 1e-9);
    EXPECT_EQ((back.position[k] - log.position[k]).norm(), 0.0);
    EXPECT_EQ(back.command[k][2], log.command[k][2]);
    EXPECT_EQ(back.speed[k][1], log.speed[k][1]);
    EXPECT_EQ(back.airborne[k], log.airborne[k]);
  }
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  ASSERT_EQ(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.15 * 0.88);
}

TEST(McapSource, RealTimeIsJoinedOnTime) {
  const auto log = thrust_scale_flight();
  const auto path = temp_mcap("realtime");
  ASSERT_EQ(write_realtime_mcap(log, path, {}), "");
  mf::FlightLog back;
  mf::SourceReport report;
  ASSERT_EQ(mf::load_mcap(path, {}, back, report), "");
  std::filesystem::remove(path);
  EXPECT_EQ(report.join, "time");
  const double airborne = mf::airborne_seconds(log.t, log.airborne);
  EXPECT_NEAR(report.airborne_s, airborne, 0.05 * airborne);
  EXPECT_GE(report.fraction(), mf::kMinCoverage);
  EXPECT_GT(report.used_s, 0.9 * airborne);
  ASSERT_TRUE(back.has_speed());
  // Times start at the first state, not at the clock's zero.
  EXPECT_LT(back.t.front(), 1e-9);
  EXPECT_NEAR(back.t.back(), log.t.back(), 0.01);
  // The joined command of an interval is the one the plant held then: within the jitter of a
  // step, so within the change of one step.
  size_t checked = 0;
  for (size_t k = 100; k + 100 < back.size(); k += 101) {
    const size_t j = static_cast<size_t>(std::lround(back.t[k] / (log.t[1] - log.t[0])));
    const double change = std::abs(log.command[j][0] - log.command[j - 1][0]) + std::abs(log.command[j + 1][0] - log.command[j][0]);
    EXPECT_NEAR(back.command[k][0], log.command[j][0], change + 1e-6) << k;
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  // The concealed effect comes out as it does from the lockstep recording.
  mf::Diagnosis d;
  ASSERT_EQ(mf::diagnose(back, fm::VehicleModel{}, {}, d), "");
  ASSERT_GE(d.effects.size(), 1u);
  EXPECT_EQ(d.effects[0].name, "thrust_scale");
  EXPECT_NEAR(d.effects[0].params.at("scale"), 0.88, 0.15 * 0.88);
}

TEST(McapSource, LongHoleInTheCommandsIsRefused) {
  RealTimeOptions o;
  o.hole_from_s = 10.0, o.hole_to_s = 18.0;
  const auto path = temp_mcap("hole");
  ASSERT_EQ(write_realtime_mcap(thrust_scale_flight(), path, o), "");
  mf::FlightLog back;
  mf::SourceReport report;
  const std::string e = mf::load_mcap(path, {}, back, report);
  std::filesystem::remove(path);
  EXPECT_LT(report.fraction(), mf::kMinCoverage);
  EXPECT_NEAR(report.airborne_s - report.used_s, 8.0, 0.5);
  EXPECT_NE(e.find("can be used, at least 80 %"), std::string::npos) << e;
  EXPECT_NE(e.find("no fresh actuator command"), std::string::npos) << e;
  EXPECT_NE(e.find("from t = 10.0"), std::string::npos) << e;
}
