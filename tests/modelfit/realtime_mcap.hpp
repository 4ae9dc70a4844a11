#pragma once
// A FlightLog written as flight-recorder writes a real-time flight, for the tests of the time join.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "flight/dds/topics.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/rec/mcap_writer.hpp"
#include "flight_log.hpp"

namespace flight::modelfit::test {

namespace rt_detail {
template <typename T, typename PubSub>
inline std::vector<uint8_t> encode(const T& m) {
  PubSub ps;
  auto* data = const_cast<T*>(&m);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.getSerializedSizeProvider(data)());
  ps.serialize(data, &payload);
  return {payload.data, payload.data + payload.length};
}

}  // namespace rt_detail

struct RealTimeOptions {
  double jitter_s = 0.0004;          // each message's time, uniformly within +- this of its step
  double drop_state = 0.02;          // share of states lost
  double hole_from_s = -1.0, hole_to_s = -1.0;  // no commands recorded in between
  uint64_t seed = 7;
};

// The log as flight-recorder writes a real-time flight: each state and motor feedback sampled at
// a jittered time (interpolated between the log's samples, so that its stamp is true), each
// command stamped with jitter of its own around the step it was held from, steps that never pair
// (commands say step 0, as a controller running on its own timer does), the clock offset from
// zero, and some states lost.
inline std::string write_realtime_mcap(const FlightLog& log, const std::string& path, const RealTimeOptions& o) {
  namespace msg = flight::msg;
  namespace topic = flight::dds::topic;
  flight::rec::McapWriter w;
  if (auto e = w.open(path, {}); !e.empty()) return e;
  const uint16_t c_truth = w.add_channel(w.add_schema("flight::msg::PlantTruth", "omgidl", ""), topic::plant_truth, "cdr");
  const uint16_t c_cmd = w.add_channel(w.add_schema("flight::msg::ActuatorCommand", "omgidl", ""), topic::actuator_command, "cdr");
  const uint16_t c_fb = w.add_channel(w.add_schema("flight::msg::MotorFeedback", "omgidl", ""), topic::motor_feedback, "cdr");
  const bool imu = log.accel.size() == log.size() && log.gyro.size() == log.size();
  const uint16_t c_imu = imu ? w.add_channel(w.add_schema("flight::msg::ImuSample", "omgidl", ""), topic::imu_sample, "cdr") : 0;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> jitter(-o.jitter_s, o.jitter_s), u(0.0, 1.0);
  const double clock0 = 1234.5;  // a monotonic clock does not start at the flight
  auto ns = [&](double t) { return static_cast<uint64_t>(std::llround((clock0 + t) * 1e9)); };
  for (size_t k = 0; k < log.size(); ++k) {
    // The state at t_k + dt, from the samples around it.
    const double dt = k == 0 || k + 1 == log.size() ? 0.0 : jitter(rng);
    const size_t k2 = dt < 0 ? k - 1 : std::min(k + 1, log.size() - 1);
    const double a = k2 == k ? 0.0 : std::abs(dt) / std::abs(log.t[k2] - log.t[k]);
    auto mix = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) -> Eigen::Vector3d { return (1 - a) * x + a * y; };
    const uint64_t t_state = ns(log.t[k] + dt);
    const uint64_t t_cmd = ns(log.t[k] + jitter(rng));
    auto put = [&](uint16_t ch, uint64_t t, const std::vector<uint8_t>& b) { return w.write(ch, t, t, b.data(), b.size()); };
    // The IMU sampled when the state was (flight-sim stamps both with the step's time), step 0
    // as in real time, and never lost: a lost state must not take its IMU sample with it.
    if (imu) {
      msg::ImuSample m;
      m.stamp_ns(t_state);
      m.sample_stamp_ns(t_state);
      m.step(0);
      for (size_t i = 0; i < 3; ++i) {
        const auto j = static_cast<int>(i);
        m.accel_mps2()[i] = mix(log.accel[k], log.accel[k2])[j];
        m.gyro_radps()[i] = mix(log.gyro[k], log.gyro[k2])[j];
      }
      if (auto e = put(c_imu, t_state, rt_detail::encode<msg::ImuSample, msg::ImuSamplePubSubType>(m)); !e.empty()) return e;
    }
    if (u(rng) >= o.drop_state) {
      msg::PlantTruth s;
      s.stamp_ns(t_state);
      s.step(1000 + k);
      s.landed(!log.airborne[k]);
      for (size_t i = 0; i < 3; ++i) {
        const auto j = static_cast<int>(i);
        s.position_m()[i] = mix(log.position[k], log.position[k2])[j];
        s.velocity_mps()[i] = mix(log.velocity[k], log.velocity[k2])[j];
        s.angular_velocity_radps()[i] = mix(log.omega[k], log.omega[k2])[j];
      }
      const auto q = log.attitude[k].slerp(a, log.attitude[k2]);
      s.attitude_q({q.w(), q.x(), q.y(), q.z()});
      s.rotor_count(4);
      Rotors speed{};
      for (size_t i = 0; i < 8; ++i) speed[i] = (1 - a) * log.speed[k][i] + a * log.speed[k2][i];
      s.rotor_speed_radps(speed);
      if (auto e = put(c_truth, t_state, rt_detail::encode<msg::PlantTruth, msg::PlantTruthPubSubType>(s)); !e.empty()) return e;
      msg::MotorFeedback f;
      f.stamp_ns(t_state);
      f.count(4);
      f.rotor_speed_radps(speed);
      if (auto e = put(c_fb, t_state, rt_detail::encode<msg::MotorFeedback, msg::MotorFeedbackPubSubType>(f)); !e.empty()) return e;
    }
    if (log.t[k] >= o.hole_from_s && log.t[k] < o.hole_to_s) continue;
    msg::ActuatorCommand c;
    c.stamp_ns(t_cmd);
    c.step(0);
    c.armed(true);
    c.count(4);
    for (size_t i = 0; i < 8; ++i) c.rotor_speed_radps()[i] = log.command[k][i];
    if (auto e = put(c_cmd, t_cmd, rt_detail::encode<msg::ActuatorCommand, msg::ActuatorCommandPubSubType>(c)); !e.empty()) return e;
  }
  return w.close();
}

}  // namespace flight::modelfit::test
