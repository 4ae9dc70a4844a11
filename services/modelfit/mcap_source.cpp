#include "mcap_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "flight/dds/topics.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "flight/rec/mcap_reader.hpp"
#include "flight/rec/mcap_writer.hpp"
#include "time_join.hpp"

namespace flight::modelfit {

namespace fm = flight::msg;
namespace topic = flight::dds::topic;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

template <typename T, typename PubSub>
bool decode(const rec::Message& msg, T& out) {
  if (msg.data.size() < 4 || msg.data.size() > UINT32_MAX) return false;
  PubSub ps;
  SerializedPayload_t payload(static_cast<uint32_t>(msg.data.size()));
  std::memcpy(payload.data, msg.data.data(), msg.data.size());
  payload.length = static_cast<uint32_t>(msg.data.size());
  try {
    return ps.deserialize(&payload, &out);
  } catch (...) {
    return false;  // Fast CDR throws on a short payload
  }
}

template <typename T, typename PubSub>
std::vector<uint8_t> encode(const T& m) {
  PubSub ps;
  auto* data = const_cast<T*>(&m);
  SerializedPayload_t payload(ps.getSerializedSizeProvider(data)());
  ps.serialize(data, &payload);
  return {payload.data, payload.data + payload.length};
}

using Sample = TimedState;

// The lockstep join: the command answering step k is held from the state of step k to the next.
// Keeps the steps that have a state and a command (and a speed when speeds are used), in order;
// a missing step ends the usable stretch there rather than bridging a gap.
void join_on_step(const std::map<uint64_t, Sample>& state, const std::map<uint64_t, Rotors>& commands,
                  const std::map<uint64_t, Rotors>& speeds, const std::map<uint64_t, uint64_t>& step_of_stamp,
                  const std::map<uint64_t, TimedImu>& imu, bool want_speeds, bool estimate, FlightLog& out) {
  out = FlightLog{};
  bool use_speeds = want_speeds && !speeds.empty();
  // The IMU sample of a step is the one the step's state was computed with; a lost one leaves its
  // sample out of the fit, and with many lost the IMU is not used (as the speeds).
  const bool use_imu = !imu.empty() && imu.size() >= state.size() * 95 / 100;
  std::map<uint64_t, Rotors> speed_by_step;
  if (use_speeds)
    for (const auto& [stamp, r] : speeds)
      if (auto it = step_of_stamp.find(stamp); it != step_of_stamp.end()) speed_by_step[it->second] = r;
  // Motor feedback is best effort even in lockstep: a lost sample is taken from the plant truth
  // when there is one, else held over and left out of the fit; if many are missing the speeds are
  // not used at all.
  if (speed_by_step.size() < state.size() * 95 / 100) use_speeds = false;
  std::optional<uint64_t> last;
  Rotors held_speed{};
  bool have_speed = false;
  for (const auto& [step, s] : state) {
    const auto c = commands.find(step);
    if (c == commands.end()) {
      if (!out.t.empty()) break;
      continue;
    }
    bool speed_missing = false;
    if (use_speeds) {
      if (const auto w = speed_by_step.find(step); w != speed_by_step.end()) {
        held_speed = w->second, have_speed = true;
      } else if (!estimate) {
        held_speed = s.rotor, have_speed = true;  // the simulator's feedback is its truth
      } else {
        speed_missing = true;  // held over, and the sample left out of the fit
      }
      if (!have_speed) continue;
    }
    if (last && step != *last + 1) break;
    last = step;
    bool imu_missing = false;
    if (use_imu) {
      const auto i = imu.find(step);
      imu_missing = i == imu.end();
      const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      out.accel.push_back(imu_missing ? nan : i->second.accel);
      out.gyro.push_back(imu_missing ? nan : i->second.gyro);
    }
    out.t.push_back(s.t);
    out.position.push_back(s.p);
    out.velocity.push_back(s.v);
    out.attitude.push_back(s.q);
    out.omega.push_back(s.w);
    out.command.push_back(c->second);
    if (use_speeds) out.speed.push_back(held_speed);
    out.airborne.push_back(s.airborne && !speed_missing && !imu_missing ? 1 : 0);
  }
}

}  // namespace

std::string load_mcap(const std::string& path, const McapSourceOptions& opts, FlightLog& out) {
  SourceReport ignored;
  return load_mcap(path, opts, out, ignored);
}

std::string load_mcap(const std::string& path, const McapSourceOptions& opts, FlightLog& out, SourceReport& report) {
  report = SourceReport{};
  rec::McapReader reader;
  if (auto e = reader.open(path, {.allow_truncated = true}); !e.empty()) return path + ": " + e;
  if (!reader.warning().empty())
    report.warnings.push_back("the recording is cut short (" + reader.warning() +
                              "): only the flight up to there is diagnosed");
  // Channels by their topic without the vehicle namespace, for the one vehicle read.
  std::set<std::string> vehicles;
  for (const auto& [id, c] : reader.channels()) {
    const auto name = topic::split_scoped(c.topic);
    if (name.topic.rfind("flight/", 0) == 0) vehicles.insert(name.vehicle);
  }
  auto listed = [&] {
    std::string l;
    for (const auto& v : vehicles) l += (l.empty() ? "" : ", ") + (v.empty() ? std::string("(none)") : v);
    return l;
  };
  std::string vehicle = opts.vehicle;
  if (vehicle.empty() && vehicles.size() > 1)
    return path + ": holds the flights of several vehicles (" + listed() + "); choose one with --vehicle";
  if (vehicle.empty() && vehicles.size() == 1) vehicle = *vehicles.begin();
  if (!vehicles.empty() && !vehicles.count(vehicle)) return path + ": no vehicle '" + vehicle + "' in it (it holds " + listed() + ")";
  std::map<uint16_t, std::string> topics;
  for (const auto& [id, c] : reader.channels())
    if (const auto name = topic::split_scoped(c.topic); name.vehicle == vehicle) topics[id] = name.topic;
  bool has_truth = false, has_estimate = false;
  for (const auto& [id, t] : topics) has_truth |= t == topic::plant_truth, has_estimate |= t == topic::state_estimate;
  const bool estimate = opts.use_estimate || !has_truth || (opts.estimate_when_recorded && has_estimate);
  report.state = estimate ? topic::state_estimate : topic::plant_truth;
  const bool want_imu = opts.imu == McapSourceOptions::Imu::on || (opts.imu == McapSourceOptions::Imu::automatic && estimate);
  std::map<uint64_t, Sample> state;          // by step
  std::map<uint64_t, Rotors> commands;       // by step
  std::map<uint64_t, Rotors> speeds;         // by stamp
  std::map<uint64_t, uint64_t> step_of_stamp;
  std::map<uint64_t, TimedImu> imu_by_step;
  std::vector<TimedImu> timed_imu;
  // The same streams on their own times, for a recording whose steps do not pair (real time).
  std::vector<Sample> timed_states;
  std::vector<TimedRotors> timed_commands, timed_speeds;
  int rotors_commanded = 0;
  for (const auto& m : reader.messages()) {
    const auto tit = topics.find(m.channel_id);
    if (tit == topics.end()) continue;  // another vehicle's
    const std::string& tp = tit->second;
    if (tp == topic::plant_truth && !estimate) {
      fm::PlantTruth s;
      if (!decode<fm::PlantTruth, fm::PlantTruthPubSubType>(m, s)) return path + ": a PlantTruth message does not decode";
      const auto& q = s.attitude_q();
      state[s.step()] = {static_cast<double>(s.stamp_ns()) * 1e-9,
                         {s.position_m()[0], s.position_m()[1], s.position_m()[2]},
                         {s.velocity_mps()[0], s.velocity_mps()[1], s.velocity_mps()[2]},
                         {s.angular_velocity_radps()[0], s.angular_velocity_radps()[1], s.angular_velocity_radps()[2]},
                         Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                         !s.landed()};
      for (size_t i = 0; i < 8; ++i) state[s.step()].rotor[i] = s.rotor_speed_radps()[i];
      state[s.step()].has_rotor = true;
      step_of_stamp[s.stamp_ns()] = s.step();
      timed_states.push_back(state[s.step()]);
    } else if (tp == topic::state_estimate && estimate) {
      fm::StateEstimate s;
      if (!decode<fm::StateEstimate, fm::StateEstimatePubSubType>(m, s)) return path + ": a StateEstimate message does not decode";
      const auto& q = s.attitude_q();
      const bool valid = (s.flags() & fm::ESTIMATE_VALID) != 0;
      state[s.step()] = {static_cast<double>(s.stamp_ns()) * 1e-9,
                         {s.position_m()[0], s.position_m()[1], s.position_m()[2]},
                         {s.velocity_mps()[0], s.velocity_mps()[1], s.velocity_mps()[2]},
                         {s.angular_velocity_radps()[0], s.angular_velocity_radps()[1], s.angular_velocity_radps()[2]},
                         Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                         valid && s.position_m()[2] > 0.02};  // no landed flag: judge contact by height
      step_of_stamp[s.stamp_ns()] = s.step();
      // In real time the estimate is sent after the IMU sample it describes: it holds at that sample's time.
      timed_states.push_back(state[s.step()]);
      if (s.sample_stamp_ns() != 0) timed_states.back().t = static_cast<double>(s.sample_stamp_ns()) * 1e-9;
    } else if (tp == topic::actuator_command) {
      fm::ActuatorCommand c;
      if (!decode<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(m, c)) return path + ": an ActuatorCommand does not decode";
      Rotors r{};
      for (size_t i = 0; i < r.size(); ++i) r[i] = c.armed() ? c.rotor_speed_radps()[i] : 0.0;
      commands[c.step()] = r;
      timed_commands.push_back({static_cast<double>(c.stamp_ns()) * 1e-9, r});
      rotors_commanded = std::max(rotors_commanded, static_cast<int>(c.count()));
    } else if (tp == topic::imu_sample && want_imu) {
      fm::ImuSample s;
      if (!decode<fm::ImuSample, fm::ImuSamplePubSubType>(m, s)) return path + ": an ImuSample does not decode";
      TimedImu x;
      x.t = static_cast<double>(s.sample_stamp_ns() != 0 ? s.sample_stamp_ns() : s.stamp_ns()) * 1e-9;
      x.accel = Eigen::Vector3d(s.accel_mps2()[0], s.accel_mps2()[1], s.accel_mps2()[2]);
      x.gyro = Eigen::Vector3d(s.gyro_radps()[0], s.gyro_radps()[1], s.gyro_radps()[2]);
      imu_by_step[s.step()] = x;  // real time says step 0 for all: too few to be used by step
      timed_imu.push_back(x);
    } else if (tp == topic::motor_feedback && opts.use_speeds) {
      fm::MotorFeedback f;
      if (!decode<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(m, f)) return path + ": a MotorFeedback does not decode";
      Rotors r{};
      for (size_t i = 0; i < r.size(); ++i) r[i] = f.rotor_speed_radps()[i];
      speeds[f.stamp_ns()] = r;
      timed_speeds.push_back({static_cast<double>(f.stamp_ns()) * 1e-9, r});
    }
  }
  if (state.empty()) return path + ": no " + std::string(estimate ? topic::state_estimate : topic::plant_truth) + " messages";
  if (commands.empty()) return path + ": no " + std::string(topic::actuator_command) + " messages";
  // Lockstep recordings pair every command with its step's state; when that join leaves out too
  // much of the flight the steps do not pair (real time), and the streams are joined on time.
  std::vector<double> step_t;
  std::vector<uint8_t> step_air;
  for (const auto& [step, s] : state) step_t.push_back(s.t), step_air.push_back(s.airborne ? 1 : 0);
  join_on_step(state, commands, speeds, step_of_stamp, imu_by_step, opts.use_speeds, estimate, out);
  report.join = "step";
  report.airborne_s = airborne_seconds(step_t, step_air);
  report.used_s = out.check().empty() ? airborne_seconds(out.t, out.airborne) : 0.0;
  if (report.fraction() < kMinCoverage) {
    FlightLog timed;
    SourceReport by_time;
    by_time.warnings = report.warnings;
    by_time.state = report.state;
    if (join_on_time(timed_states, timed_commands, opts.use_speeds ? timed_speeds : std::vector<TimedRotors>{}, timed_imu,
                     timed, by_time).empty() &&
        timed.check().empty() && by_time.fraction() > report.fraction()) {
      out = std::move(timed);
      report = std::move(by_time);
    } else if (report.unusable.empty() && !out.t.empty()) {
      report.unusable = "the steps of commands and states stop pairing after t = " + std::to_string(out.t.back()) + " s";
    }
  }
  out.rotors = rotors_commanded;
  if (!timed_imu.empty() && out.accel.empty())
    report.warnings.push_back("the IMU samples cover too little of the flight: forces and rates come from the state's differences");
  if (auto e = out.check(); !e.empty()) return path + ": " + e;
  return coverage_error(path, report);
}

std::string write_mcap(const FlightLog& log, const std::string& path) {
  rec::McapWriter w;
  rec::WriterOptions o;
  if (auto e = w.open(path, o); !e.empty()) return e;
  const uint16_t s_truth = w.add_schema("flight::msg::PlantTruth", "omgidl", "");
  const uint16_t s_cmd = w.add_schema("flight::msg::ActuatorCommand", "omgidl", "");
  const uint16_t s_fb = w.add_schema("flight::msg::MotorFeedback", "omgidl", "");
  const uint16_t c_truth = w.add_channel(s_truth, topic::plant_truth, "cdr");
  const uint16_t c_cmd = w.add_channel(s_cmd, topic::actuator_command, "cdr");
  const uint16_t c_fb = w.add_channel(s_fb, topic::motor_feedback, "cdr");
  const bool imu = log.accel.size() == log.size() && log.gyro.size() == log.size();
  const uint16_t c_imu = imu ? w.add_channel(w.add_schema("flight::msg::ImuSample", "omgidl", ""), topic::imu_sample, "cdr") : 0;
  for (size_t k = 0; k < log.size(); ++k) {
    const auto ns = static_cast<uint64_t>(std::llround(log.t[k] * 1e9));
    fm::PlantTruth s;
    s.stamp_ns(ns);
    s.step(k);
    s.seq(static_cast<uint32_t>(k));
    s.landed(!log.airborne[k]);
    for (int i = 0; i < 3; ++i) {
      s.position_m()[static_cast<size_t>(i)] = log.position[k][i];
      s.velocity_mps()[static_cast<size_t>(i)] = log.velocity[k][i];
      s.angular_velocity_radps()[static_cast<size_t>(i)] = log.omega[k][i];
    }
    const auto& q = log.attitude[k];
    s.attitude_q({q.w(), q.x(), q.y(), q.z()});
    s.rotor_count(4);
    fm::ActuatorCommand c;
    c.stamp_ns(ns);
    c.step(k);
    c.armed(true);
    c.count(4);
    for (size_t i = 0; i < 8; ++i) c.rotor_speed_radps()[i] = log.command[k][i];
    auto put = [&](uint16_t ch, const std::vector<uint8_t>& b) { return w.write(ch, ns, ns, b.data(), b.size()); };
    if (auto e = put(c_truth, encode<fm::PlantTruth, fm::PlantTruthPubSubType>(s)); !e.empty()) return e;
    if (auto e = put(c_cmd, encode<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(c)); !e.empty()) return e;
    if (log.has_speed()) {
      fm::MotorFeedback f;
      f.stamp_ns(ns);
      f.count(4);
      for (size_t i = 0; i < 8; ++i) f.rotor_speed_radps()[i] = log.speed[k][i];
      if (auto e = put(c_fb, encode<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(f)); !e.empty()) return e;
    }
    if (imu) {
      fm::ImuSample m;
      m.stamp_ns(ns);
      m.sample_stamp_ns(ns);
      m.seq(static_cast<uint32_t>(k));
      m.step(k);
      for (size_t i = 0; i < 3; ++i) {
        m.accel_mps2()[i] = log.accel[k][static_cast<int>(i)];
        m.gyro_radps()[i] = log.gyro[k][static_cast<int>(i)];
      }
      if (auto e = put(c_imu, encode<fm::ImuSample, fm::ImuSamplePubSubType>(m)); !e.empty()) return e;
    }
  }
  return w.close();
}

}  // namespace flight::modelfit
