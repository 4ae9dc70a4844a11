// Messages: a round trip of every IDL type through Fast DDS between two processes.
//
// DdsRoundtrip.<Type>: the fixture starts flight-test-dds-echo (a separate process) on a domain of
// its own; the test fills a <Type> with distinctive non-default values in every field, publishes it
// on "test/<Type>" and expects the identical sample back on "test/<Type>/echo" (generated
// operator==, plus a few fields checked by hand so that a degenerate operator== cannot pass).
//
// DdsRoundtripSizes.*: what fastddsgen 2.3 says about each type's size. The hot-path types must be
// bounded and plain (fixed-size, no strings or sequences: the precondition for Fast DDS data sharing
// without copies), their maximum serialized size (m_typeSize) must be exactly the size of any
// sample, and their in-memory layout must be their CDR layout. The control types carry strings and
// must say so (not bounded; size grows with the text).
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include "flight/dds/participant.hpp"
#include "flight/dds/qos.hpp"
#include "flight/dds/wait.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ControlReplyPubSubTypes.h"
#include "flight/msg/ControlRequestPubSubTypes.h"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MocapPosePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"
#include "test_domain.hpp"

#ifndef FLIGHT_DDS_ECHO_PATH
#error "FLIGHT_DDS_ECHO_PATH (path of flight-test-dds-echo) must be defined by the build"
#endif

extern char** environ;

namespace {

namespace m = flight::msg;
using namespace std::chrono_literals;

constexpr auto kMatchTimeout = 10s;
constexpr auto kEchoTimeout = 10s;
// Discovery is not symmetric in time: our reader may have matched the echo's writer before that
// writer has matched our reader, and a volatile writer drops what it sends to a reader it does not
// know yet. So the sample is sent again (unchanged) every kResendPeriod until the echo arrives.
// (Seen on the hot-path types, which Fast DDS delivers by data sharing as soon as our writer has
// matched: the echo answers within a millisecond, before its own writer knows us. The sends count
// is recorded as a test property.)
constexpr auto kResendPeriod = 100ms;

// ---- distinctive values -------------------------------------------------------------------------
// 64-bit values with bytes that differ from each other and the top bit set in some, 32-bit values
// that do not fit 16 bits, doubles that are neither integers nor short binary fractions, every field
// different from the others so that a swapped or shifted field cannot compare equal.
constexpr uint64_t kStamp = 1'700'000'000'123'456'789ULL;
constexpr uint64_t kSampleStamp = 0xFEDCBA9876543210ULL;
constexpr uint64_t kMocapStamp = 0x0123456789ABCDEFULL;
constexpr uint64_t kStep = 0x1122334455667788ULL;
constexpr uint32_t kSeq = 0xCAFEF00Du;

template <typename T, std::size_t N>
void fill(std::array<T, N>& a, T first, T stride) {
  T v = first;
  for (auto& x : a) {
    x = v;
    v = static_cast<T>(v + stride);
  }
}

template <std::size_t N>
void fill_text(std::array<char, N>& a, const char* text) {
  // Every element set: the text, its NUL, then a pattern up to a final NUL, so that an element
  // dropped or reordered anywhere in the array shows.
  const std::size_t len = std::strlen(text);
  for (std::size_t i = 0; i < N; ++i) a[i] = static_cast<char>('a' + static_cast<int>(i % 26));
  std::memcpy(a.data(), text, std::min(len, N - 1));
  a[std::min(len, N - 1)] = '\0';
  a[N - 1] = '\0';
}

m::ImuSample make_imu() {
  m::ImuSample s;
  s.stamp_ns(kStamp);
  s.sample_stamp_ns(kSampleStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.gyro_radps({0.0123456789, -1.987654321, 3.14159265358979});
  s.accel_mps2({-0.25e-3, 1.0e-300, 9.80665});
  return s;
}

m::MocapPose make_mocap() {
  m::MocapPose s;
  s.stamp_ns(kStamp);
  s.sample_stamp_ns(kSampleStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.valid(true);
  s.position_m({-12.345, 67.891, 0.321});
  s.attitude_q({0.9238795325, 0.0101, -0.3826834324, 0.0202});
  return s;
}

m::StateEstimate make_estimate() {
  m::StateEstimate s;
  s.stamp_ns(kStamp);
  s.sample_stamp_ns(kSampleStamp);
  s.mocap_sample_stamp_ns(kMocapStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.flags(m::ESTIMATE_VALID | m::ESTIMATE_MOCAP_FRESH | 0x80000000u);
  s.position_m({1.5e3, -2.25e-2, 3.125});
  s.velocity_mps({-0.7, 0.11, -13.0001});
  s.attitude_q({0.5, -0.5, 0.49, -0.51});
  s.angular_velocity_radps({1e-9, -2e-9, 3.3});
  return s;
}

m::Setpoint make_setpoint() {
  m::Setpoint s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.phase(-123456);
  s.position_m({10.1, -20.2, 30.3});
  s.velocity_mps({-0.404, 0.505, -0.606});
  s.acceleration_mps2({7.07, -8.08, 9.09});
  s.yaw_rad(-2.718281828);
  return s;
}

m::ActuatorCommand make_actuator() {
  m::ActuatorCommand s;
  s.stamp_ns(kStamp);
  s.sample_stamp_ns(kSampleStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.armed(true);
  s.count(7);
  fill(s.rotor_speed_radps(), 401.25, 17.125);
  return s;
}

m::MotorFeedback make_motor() {
  m::MotorFeedback s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.count(6);
  fill(s.rotor_speed_radps(), 512.5, -3.75);
  fill(s.voltage_v(), 16.81, -0.013);
  fill(s.current_a(), 0.42, 1.7);
  fill(s.error_count(), 0x10000001u, 0x01010101u);
  return s;
}

m::PlantTruth make_truth() {
  m::PlantTruth s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.landed(true);
  s.crashed(true);
  s.position_m({-1.01, 2.02, -3.03});
  s.velocity_mps({4.04, -5.05, 6.06});
  s.attitude_q({0.7071067812, 0.0, 0.7071067811, -1e-6});
  s.angular_velocity_radps({-0.17, 0.29, -0.31});
  s.acceleration_mps2({0.001, -0.002, -9.81});
  s.rotor_count(5);
  fill(s.rotor_speed_radps(), -650.5, 33.25);
  return s;
}

m::LoopTiming timing(uint64_t count, double base_us) {
  m::LoopTiming t;
  t.count(count);
  t.p50_us(base_us);
  t.p99_us(base_us * 3.1);
  t.p999_us(base_us * 7.3);
  t.max_us(base_us * 19.7);
  return t;
}

m::ControllerStatus make_status() {
  m::ControllerStatus s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.step(kStep);
  s.armed(true);
  s.mode(m::MODE_FAILSAFE_DESCEND);
  fill_text(s.controller(), "state_feedback_observer");
  s.mission_phase(-42);
  s.mission_complete(true);
  s.cycles(0xA1A2A3A4A5A6A7A8ULL);
  s.overruns(0x0000000100000002ULL);
  s.estimate_rejected(77777);
  s.plugin_errors(0xFFFFFFFFFFFFFFFEULL);
  s.wake_latency(timing(1000001, 12.5));
  s.cycle_time(timing(2000002, 43.25));
  s.input_age(timing(3000003, 876.125));
  fill_text(s.last_event(), "failsafe: estimate stale for 52 ms -> controlled descent");
  return s;
}

m::ControlRequest make_request() {
  m::ControlRequest s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.request_id(0xBADC0FFEE0DDF00DULL);
  s.client_id(0x8BADF00Du);
  s.kind(m::REQUEST_MISSION);
  s.position_m({-3.5, 4.25, 12.0625});
  s.yaw_rad(1.0471975512);
  s.argument("/etc/flight/missions/figure_eight (\xC3\xA9t\xC3\xA9) v2.yaml");
  return s;
}

// A REQUEST_STATUS reply carries a JSON document; make it longer than the 255 characters that
// fastddsgen budgets for an unbounded string in m_typeSize, as a real status reply can be.
std::string long_status_json() {
  std::string j = "{\"mode\":\"MODE_POSITION\",\"controllers\":[";
  for (int i = 0; i < 40; ++i) {
    if (i) j += ',';
    j += "{\"name\":\"plugin_" + std::to_string(i) + "\",\"p99_us\":" + std::to_string(10.5 + i) + "}";
  }
  j += "]}";
  return j;
}

m::ControlReply make_reply() {
  m::ControlReply s;
  s.stamp_ns(kStamp);
  s.seq(kSeq);
  s.request_id(0xBADC0FFEE0DDF00DULL);
  s.client_id(0x8BADF00Du);
  s.ok(true);
  s.message(long_status_json());
  return s;
}

// ---- the echo process and the round trip ---------------------------------------------------------

template <typename T>
struct Mailbox {
  std::mutex mu;
  std::condition_variable cv;
  std::optional<T> first;
  int count = 0;
};

template <typename PubSub>
std::string short_type_name() {
  PubSub ps;
  const std::string full = ps.getName();
  const auto pos = full.rfind("::");
  return pos == std::string::npos ? full : full.substr(pos + 2);
}

class DdsRoundtrip : public ::testing::Test {
 protected:
  void SetUp() override {
    // One domain per test process so that tests run side by side (ctest -j) do not hear each other.
    domain_ = flight::test::leased_domain(150, 209);
    const std::string domain_arg = std::to_string(domain_);
    char* args[] = {const_cast<char*>(FLIGHT_DDS_ECHO_PATH), const_cast<char*>(domain_arg.c_str()),
                    nullptr};
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, FLIGHT_DDS_ECHO_PATH, nullptr, nullptr, args, environ);
    ASSERT_EQ(rc, 0) << "cannot start " << FLIGHT_DDS_ECHO_PATH << ": " << std::strerror(rc);
    echo_pid_ = pid;
    std::string err;
    participant_ = flight::dds::Participant::create(domain_, "dds_roundtrip_test", err);
    ASSERT_TRUE(participant_) << err;
  }

  void TearDown() override {
    participant_.reset();
    if (echo_pid_ <= 0) return;
    int status = 0;
    if (!echo_exited_) {
      kill(echo_pid_, SIGTERM);
      const auto deadline = std::chrono::steady_clock::now() + 3s;
      pid_t r = 0;
      while ((r = waitpid(echo_pid_, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(10ms);
      if (r == 0) {
        kill(echo_pid_, SIGKILL);
        waitpid(echo_pid_, &status, 0);
        ADD_FAILURE() << "flight-test-dds-echo ignored SIGTERM for 3 s and was killed";
        return;
      }
    } else {
      status = echo_status_;
    }
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "flight-test-dds-echo did not exit 0 on SIGTERM (wait status " << status << ")";
  }

  bool echo_alive() {
    if (echo_exited_) return false;
    if (waitpid(echo_pid_, &echo_status_, WNOHANG) == echo_pid_) echo_exited_ = true;
    return !echo_exited_;
  }

  // Publishes `sample` on test/<Type> and returns the first sample echoed on test/<Type>/echo, or
  // nullopt (with the reason recorded as a failure).
  template <typename PubSub>
  std::optional<typename PubSub::type> round_trip(const typename PubSub::type& sample) {
    using T = typename PubSub::type;
    using flight::dds::QosKind;
    const std::string name = short_type_name<PubSub>();
    std::string err;
    auto box = std::make_shared<Mailbox<T>>();
    auto reader = participant_->reader<T, PubSub>(
        "test/" + name + "/echo", QosKind::command,
        [box](const T& s) {
          {
            std::lock_guard<std::mutex> l(box->mu);
            if (!box->first) box->first = s;
            ++box->count;
          }
          box->cv.notify_all();
        },
        err);
    if (!reader) {
      ADD_FAILURE() << err;
      return std::nullopt;
    }
    auto writer = participant_->writer<T, PubSub>("test/" + name, QosKind::command, err);
    if (!writer) {
      ADD_FAILURE() << err;
      participant_->close(reader);
      return std::nullopt;
    }

    std::optional<T> got;
    const auto t0 = std::chrono::steady_clock::now();
    const bool matched = flight::dds::wait_until(
        [&] { return (writer->matched() > 0 && reader->matched() > 0) || !echo_alive(); }, kMatchTimeout);
    const auto t_matched = std::chrono::steady_clock::now();
    if (!echo_alive()) {
      ADD_FAILURE() << "flight-test-dds-echo exited early (wait status " << echo_status_ << ")";
    } else if (!matched) {
      ADD_FAILURE() << name << ": no match within 10 s (writer matched " << writer->matched()
                    << ", reader matched " << reader->matched() << ")";
    } else {
      int sends = 0;
      const auto deadline = t_matched + kEchoTimeout;
      std::unique_lock<std::mutex> l(box->mu);
      while (!box->first && std::chrono::steady_clock::now() < deadline) {
        l.unlock();
        EXPECT_TRUE(writer->write(sample)) << name << ": write failed";
        ++sends;
        l.lock();
        box->cv.wait_until(l, std::min(deadline, std::chrono::steady_clock::now() + kResendPeriod),
                           [&] { return box->first.has_value(); });
      }
      got = box->first;
      l.unlock();
      const auto t_done = std::chrono::steady_clock::now();
      if (!got) ADD_FAILURE() << name << ": no echo within 10 s of matching (" << sends << " sends)";
      const auto ms = [](auto d) { return std::chrono::duration_cast<std::chrono::milliseconds>(d).count(); };
      RecordProperty("match_ms", static_cast<int>(ms(t_matched - t0)));
      RecordProperty("echo_ms", static_cast<int>(ms(t_done - t_matched)));
      RecordProperty("sends", sends);
    }
    participant_->close(reader);
    participant_->close(writer);
    return got;
  }

  // The round trip, the generated operator==, and that the sample was not a default one to start with.
  template <typename PubSub>
  std::optional<typename PubSub::type> expect_round_trip(const typename PubSub::type& sample) {
    using T = typename PubSub::type;
    EXPECT_FALSE(sample == T{}) << "the test sample must differ from a default-constructed one";
    auto got = round_trip<PubSub>(sample);
    if (got) {
      EXPECT_TRUE(*got == sample) << short_type_name<PubSub>() << ": echoed sample differs from the one sent";
      EXPECT_FALSE(*got == T{});
    }
    return got;
  }

  int domain_ = 0;
  pid_t echo_pid_ = -1;
  bool echo_exited_ = false;
  int echo_status_ = 0;
  std::unique_ptr<flight::dds::Participant> participant_;
};

TEST_F(DdsRoundtrip, ImuSample) {
  const auto e = expect_round_trip<m::ImuSamplePubSubType>(make_imu());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->stamp_ns(), kStamp);
  EXPECT_EQ(e->sample_stamp_ns(), kSampleStamp);
  EXPECT_EQ(e->seq(), kSeq);
  EXPECT_EQ(e->step(), kStep);
  EXPECT_EQ(e->gyro_radps()[1], -1.987654321);
  EXPECT_EQ(e->accel_mps2()[1], 1.0e-300);
  EXPECT_EQ(e->accel_mps2()[2], 9.80665);
}

TEST_F(DdsRoundtrip, MocapPose) {
  const auto e = expect_round_trip<m::MocapPosePubSubType>(make_mocap());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->sample_stamp_ns(), kSampleStamp);
  EXPECT_TRUE(e->valid());
  EXPECT_EQ(e->position_m()[0], -12.345);
  EXPECT_EQ(e->attitude_q()[0], 0.9238795325);
  EXPECT_EQ(e->attitude_q()[3], 0.0202);
}

TEST_F(DdsRoundtrip, StateEstimate) {
  const auto e = expect_round_trip<m::StateEstimatePubSubType>(make_estimate());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->mocap_sample_stamp_ns(), kMocapStamp);
  EXPECT_EQ(e->flags(), 0x80000003u);
  EXPECT_EQ(e->velocity_mps()[2], -13.0001);
  EXPECT_EQ(e->attitude_q()[3], -0.51);
  EXPECT_EQ(e->angular_velocity_radps()[0], 1e-9);
}

TEST_F(DdsRoundtrip, Setpoint) {
  const auto e = expect_round_trip<m::SetpointPubSubType>(make_setpoint());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->step(), kStep);
  EXPECT_EQ(e->phase(), -123456);
  EXPECT_EQ(e->position_m()[2], 30.3);
  EXPECT_EQ(e->acceleration_mps2()[1], -8.08);
  EXPECT_EQ(e->yaw_rad(), -2.718281828);
}

TEST_F(DdsRoundtrip, ActuatorCommand) {
  const auto e = expect_round_trip<m::ActuatorCommandPubSubType>(make_actuator());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->sample_stamp_ns(), kSampleStamp);
  EXPECT_TRUE(e->armed());
  EXPECT_EQ(e->count(), 7u);
  EXPECT_EQ(e->rotor_speed_radps()[0], 401.25);
  EXPECT_EQ(e->rotor_speed_radps()[7], 401.25 + 7 * 17.125);
}

TEST_F(DdsRoundtrip, MotorFeedback) {
  const auto e = expect_round_trip<m::MotorFeedbackPubSubType>(make_motor());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->seq(), kSeq);
  EXPECT_EQ(e->count(), 6u);
  EXPECT_EQ(e->rotor_speed_radps()[7], 512.5 - 7 * 3.75);
  EXPECT_EQ(e->current_a()[0], 0.42);
  EXPECT_EQ(e->error_count()[0], 0x10000001u);
  EXPECT_EQ(e->error_count()[7], 0x10000001u + 7u * 0x01010101u);
}

TEST_F(DdsRoundtrip, PlantTruth) {
  const auto e = expect_round_trip<m::PlantTruthPubSubType>(make_truth());
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->landed());
  EXPECT_TRUE(e->crashed());
  EXPECT_EQ(e->attitude_q()[3], -1e-6);
  EXPECT_EQ(e->acceleration_mps2()[2], -9.81);
  EXPECT_EQ(e->rotor_count(), 5u);
  EXPECT_EQ(e->rotor_speed_radps()[7], -650.5 + 7 * 33.25);
}

TEST_F(DdsRoundtrip, ControllerStatus) {
  const auto e = expect_round_trip<m::ControllerStatusPubSubType>(make_status());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->mode(), m::MODE_FAILSAFE_DESCEND);
  EXPECT_STREQ(e->controller().data(), "state_feedback_observer");
  EXPECT_EQ(e->controller()[30], 'e');  // the pattern after the NUL: 'a' + 30 % 26
  EXPECT_EQ(e->controller()[31], '\0');
  EXPECT_EQ(e->mission_phase(), -42);
  EXPECT_TRUE(e->mission_complete());
  EXPECT_EQ(e->plugin_errors(), 0xFFFFFFFFFFFFFFFEULL);
  EXPECT_EQ(e->wake_latency().count(), 1000001u);
  EXPECT_EQ(e->cycle_time().p50_us(), 43.25);
  EXPECT_EQ(e->input_age().max_us(), 876.125 * 19.7);
  EXPECT_STREQ(e->last_event().data(), "failsafe: estimate stale for 52 ms -> controlled descent");
}

TEST_F(DdsRoundtrip, ControlRequest) {
  const auto sent = make_request();
  const auto e = expect_round_trip<m::ControlRequestPubSubType>(sent);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->request_id(), 0xBADC0FFEE0DDF00DULL);
  EXPECT_EQ(e->client_id(), 0x8BADF00Du);
  EXPECT_EQ(e->kind(), m::REQUEST_MISSION);
  EXPECT_EQ(e->yaw_rad(), 1.0471975512);
  EXPECT_EQ(e->argument(), sent.argument());
  EXPECT_EQ(e->argument().size(), sent.argument().size());
}

TEST_F(DdsRoundtrip, ControlReply) {
  const auto e = expect_round_trip<m::ControlReplyPubSubType>(make_reply());
  ASSERT_TRUE(e);
  EXPECT_EQ(e->request_id(), 0xBADC0FFEE0DDF00DULL);
  EXPECT_TRUE(e->ok());
  EXPECT_GT(e->message().size(), 255u);
  EXPECT_EQ(e->message(), long_status_json());
}

// ---- sizes ---------------------------------------------------------------------------------------

template <typename PubSub>
uint32_t serialized_size(PubSub& ps, const typename PubSub::type& s) {
  return ps.getSerializedSizeProvider(const_cast<typename PubSub::type*>(&s))();
}

template <typename PubSub>
typename PubSub::type make();
template <> m::ImuSample make<m::ImuSamplePubSubType>() { return make_imu(); }
template <> m::MocapPose make<m::MocapPosePubSubType>() { return make_mocap(); }
template <> m::StateEstimate make<m::StateEstimatePubSubType>() { return make_estimate(); }
template <> m::Setpoint make<m::SetpointPubSubType>() { return make_setpoint(); }
template <> m::ActuatorCommand make<m::ActuatorCommandPubSubType>() { return make_actuator(); }
template <> m::MotorFeedback make<m::MotorFeedbackPubSubType>() { return make_motor(); }
template <> m::PlantTruth make<m::PlantTruthPubSubType>() { return make_truth(); }

// Hot-path types: ImuSample, MocapPose, StateEstimate, Setpoint, ActuatorCommand, MotorFeedback,
// PlantTruth. One plain TEST each (not a typed test) so that ctest lists them by type name.
template <typename PubSub>
void expect_fixed_size_and_plain() {
  using T = typename PubSub::type;
  PubSub ps;
  // What fastddsgen 2.3 derives from the IDL: no string, sequence or enum member.
  EXPECT_TRUE(ps.is_bounded());
  EXPECT_TRUE(ps.is_plain());

  const T filled = make<PubSub>();
  const T empty{};
  const uint32_t size = serialized_size(ps, filled);
  // Fixed size: a default sample and a filled one serialize to the same number of bytes, which is
  // the maximum Fast DDS budgets for the type (m_typeSize: max CDR size + encapsulation).
  EXPECT_EQ(serialized_size(ps, empty), size);
  EXPECT_EQ(static_cast<std::size_t>(size), T::getMaxCdrSerializedSize() + 4u);
  EXPECT_EQ(ps.m_typeSize, size);
  // Plain: the C++ object is as large as its CDR body (no padding of its own), as data sharing of
  // a loaned sample without serialization requires.
  EXPECT_EQ(sizeof(T) + 4u, static_cast<std::size_t>(ps.m_typeSize));

  // Serializing into a payload of exactly m_typeSize bytes fills it, and reads back equal.
  eprosima::fastrtps::rtps::SerializedPayload_t payload(ps.m_typeSize);
  ASSERT_TRUE(ps.serialize(const_cast<T*>(&filled), &payload));
  EXPECT_EQ(payload.length, ps.m_typeSize);
  T back;
  ASSERT_TRUE(ps.deserialize(&payload, &back));
  EXPECT_TRUE(back == filled);
}

TEST(DdsRoundtripSizes, ImuSampleIsFixedSizeAndPlain) { expect_fixed_size_and_plain<m::ImuSamplePubSubType>(); }
TEST(DdsRoundtripSizes, MocapPoseIsFixedSizeAndPlain) { expect_fixed_size_and_plain<m::MocapPosePubSubType>(); }
TEST(DdsRoundtripSizes, StateEstimateIsFixedSizeAndPlain) {
  expect_fixed_size_and_plain<m::StateEstimatePubSubType>();
}
TEST(DdsRoundtripSizes, SetpointIsFixedSizeAndPlain) { expect_fixed_size_and_plain<m::SetpointPubSubType>(); }
TEST(DdsRoundtripSizes, ActuatorCommandIsFixedSizeAndPlain) {
  expect_fixed_size_and_plain<m::ActuatorCommandPubSubType>();
}
TEST(DdsRoundtripSizes, MotorFeedbackIsFixedSizeAndPlain) {
  expect_fixed_size_and_plain<m::MotorFeedbackPubSubType>();
}
TEST(DdsRoundtripSizes, PlantTruthIsFixedSizeAndPlain) { expect_fixed_size_and_plain<m::PlantTruthPubSubType>(); }

TEST(DdsRoundtripSizes, ControllerStatusIsFixedSize) {
  // No string or sequence, so every sample has the same size; fastddsgen 2.3 nevertheless reports
  // it neither bounded nor plain because of its enum member (FlightMode). Only the size is asserted:
  // ControllerStatus is a 10 Hz type, not a hot-path one.
  m::ControllerStatusPubSubType ps;
  const m::ControllerStatus filled = make_status();
  const m::ControllerStatus empty{};
  const uint32_t size = serialized_size(ps, filled);
  EXPECT_EQ(serialized_size(ps, empty), size);
  EXPECT_EQ(ps.m_typeSize, size);
  RecordProperty("is_bounded", ps.is_bounded() ? "true" : "false");
  RecordProperty("is_plain", ps.is_plain() ? "true" : "false");
}

TEST(DdsRoundtripSizes, ControlTypesAreUnbounded) {
  m::ControlRequestPubSubType req;
  m::ControlReplyPubSubType rep;
  EXPECT_FALSE(req.is_bounded());
  EXPECT_FALSE(req.is_plain());
  EXPECT_FALSE(rep.is_bounded());
  EXPECT_FALSE(rep.is_plain());

  // The serialized size follows the text.
  m::ControlRequest a = make_request();
  m::ControlRequest b = a;
  b.argument(a.argument() + std::string(100, 'x'));
  EXPECT_EQ(serialized_size(req, b), serialized_size(req, a) + 100u);

  m::ControlReply r = make_reply();
  m::ControlReply r0 = r;
  r0.message("");
  EXPECT_EQ(serialized_size(rep, r), serialized_size(rep, r0) + r.message().size());
  // m_typeSize budgets 255 characters for the string; a status reply may be longer and the round
  // trip above (DdsRoundtrip.ControlReply) shows Fast DDS still carries it.
  EXPECT_GT(serialized_size(rep, r), rep.m_typeSize);
}

}  // namespace
