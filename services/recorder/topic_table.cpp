#include "topic_table.hpp"

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "flight/dds/topics.hpp"
#include "flight/msg/ActuatorCommandPubSubTypes.h"
#include "flight/msg/ControlReplyPubSubTypes.h"
#include "flight/msg/ControlRequestPubSubTypes.h"
#include "flight/msg/ControllerStatusPubSubTypes.h"
#include "flight/msg/GroundSetpointPubSubTypes.h"
#include "flight/msg/ImuSamplePubSubTypes.h"
#include "flight/msg/MocapPosePubSubTypes.h"
#include "flight/msg/MotorFeedbackPubSubTypes.h"
#include "flight/msg/PlantTruthPubSubTypes.h"
#include "flight/msg/SetpointPubSubTypes.h"
#include "flight/msg/StateEstimatePubSubTypes.h"

namespace flight::recorder {

namespace fm = flight::msg;
using dds::QosKind;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace {

std::atomic<uint64_t> g_listener_busy_ns{0};
std::atomic<uint64_t> g_discarded{0};

uint64_t steady_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

// Column writers: scalars as they are, fixed arrays as name_0, name_1 ..., char arrays as one
// NUL-terminated string, nested structs as name.field.
struct Row {
  Columns& c;
  void put(const std::string& name, std::string v) {
    c.names.push_back(name);
    c.values.push_back(std::move(v));
  }
  void field(const std::string& name, bool v) { put(name, v ? "true" : "false"); }
  void field(const std::string& name, double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    put(name, b);
  }
  template <typename V>
    requires(std::is_integral_v<V> || std::is_enum_v<V>)
  void field(const std::string& name, V v) {
    if constexpr (std::is_enum_v<V>) put(name, std::to_string(static_cast<int64_t>(v)));
    else if constexpr (std::is_signed_v<V>) put(name, std::to_string(static_cast<int64_t>(v)));
    else put(name, std::to_string(static_cast<uint64_t>(v)));
  }
  void field(const std::string& name, const std::string& v) { put(name, v); }
  template <size_t N>
  void field(const std::string& name, const std::array<char, N>& v) {
    put(name, std::string(v.data(), strnlen(v.data(), N)));
  }
  template <typename V, size_t N>
  void field(const std::string& name, const std::array<V, N>& v) {
    for (size_t i = 0; i < N; ++i) field(name + "_" + std::to_string(i), v[i]);
  }
  void field(const std::string& name, const fm::LoopTiming& t) {
    field(name + ".count", t.count());
    field(name + ".p50_us", t.p50_us());
    field(name + ".p99_us", t.p99_us());
    field(name + ".p999_us", t.p999_us());
    field(name + ".max_us", t.max_us());
  }
};

#define F(x) r.field(#x, m.x())
void columns(const fm::ImuSample& m, Row r) { F(stamp_ns); F(sample_stamp_ns); F(seq); F(step); F(gyro_radps); F(accel_mps2); }
void columns(const fm::MocapPose& m, Row r) {
  F(stamp_ns); F(sample_stamp_ns); F(seq); F(step); F(valid); F(position_m); F(attitude_q);
}
void columns(const fm::StateEstimate& m, Row r) {
  F(stamp_ns); F(sample_stamp_ns); F(mocap_sample_stamp_ns); F(seq); F(step); F(flags); F(position_m); F(velocity_mps);
  F(attitude_q); F(angular_velocity_radps);
}
void columns(const fm::Setpoint& m, Row r) {
  F(stamp_ns); F(seq); F(step); F(phase); F(position_m); F(velocity_mps); F(acceleration_mps2); F(yaw_rad);
}
void columns(const fm::PlantTruth& m, Row r) {
  F(stamp_ns); F(seq); F(step); F(landed); F(crashed); F(position_m); F(velocity_mps); F(attitude_q);
  F(angular_velocity_radps); F(acceleration_mps2); F(rotor_count); F(rotor_speed_radps);
}
void columns(const fm::ActuatorCommand& m, Row r) {
  F(stamp_ns); F(sample_stamp_ns); F(seq); F(step); F(armed); F(count); F(rotor_speed_radps); F(controller_id);
}
void columns(const fm::MotorFeedback& m, Row r) {
  F(stamp_ns); F(seq); F(count); F(rotor_speed_radps); F(voltage_v); F(current_a); F(error_count); F(fault_flags); F(online_mask);
}
void columns(const fm::ControlRequest& m, Row r) {
  F(stamp_ns); F(seq); F(request_id); F(client_id); F(kind); F(position_m); F(yaw_rad); F(argument);
}
void columns(const fm::ControlReply& m, Row r) { F(stamp_ns); F(seq); F(request_id); F(client_id); F(ok); F(message); }
template <typename M>
  requires std::is_same_v<M, fm::ControllerStatus>
void columns(const M& m, Row r) {
  F(stamp_ns); F(seq); F(step); F(armed); F(mode); F(controller); F(mission_phase); F(mission_complete); F(cycles);
  F(overruns); F(estimate_rejected); F(plugin_errors); F(wake_latency); F(cycle_time); F(input_age);
  // Fields added to the IDL later, present only in builds that have them.
  if constexpr (requires { m.sensor_to_actuator(); }) F(sensor_to_actuator);
  if constexpr (requires { m.mocap_transport(); }) F(mocap_transport);
  F(last_event);
  F(swap_seq); F(swap_final); F(swap_from); F(swap_to); F(swap_result); F(swap_output_step); F(swap_deviation_m);
  F(swap_missed_cycles); F(swap_time_ns);
  if constexpr (requires { m.ground_setpoint_rejected(); }) F(ground_setpoint_rejected);
  if constexpr (requires { m.trigger_timeouts(); }) F(trigger_timeouts);
  if constexpr (requires { m.fallbacks(); }) F(fallbacks);
  if constexpr (requires { m.instance_id(); }) F(instance_id);
  if constexpr (requires { m.started_unix_ns(); }) F(started_unix_ns);
}
void columns(const fm::GroundSetpoint& m, Row r) {
  F(stamp_ns); F(seq); F(step); F(valid); F(position_m); F(velocity_mps); F(yaw_rad);
}
#undef F

template <typename T, typename PubSub>
class TypedSubscription : public Subscription {
 public:
  TypedSubscription(dds::Participant& p, std::unique_ptr<dds::Reader<T>> r) : p_(p), r_(std::move(r)) {}
  ~TypedSubscription() override { close(); }
  uint64_t drain(std::chrono::milliseconds limit) override { return r_ ? r_->drain(limit) : 0; }
  void close() override { p_.close(r_); }
  [[nodiscard]] int matched() const override { return r_ ? r_->matched() : 0; }

 private:
  dds::Participant& p_;
  std::unique_ptr<dds::Reader<T>> r_;
};

template <typename T, typename PubSub>
TopicType make(const char* topic, const char* type, QosKind realtime, QosKind lockstep, bool one_per_step = false) {
  TopicType t;
  t.one_per_step = one_per_step;
  t.topic = topic;
  t.type = type;
  t.schema_name = std::string("flight::msg::") + type;
  t.realtime_qos = realtime;
  t.lockstep_qos = lockstep;
  t.subscribe = [topic_name = t.topic](dds::Participant& p, const std::string& vehicle, QosKind kind, RawSink sink,
                                       std::string& err) -> std::unique_ptr<Subscription> {
    // Each reader's callback runs on one listener thread at a time; the type object and the
    // payload buffer are that callback's own.
    if (!sink) {
      // The baseline (flight-recorder record --discard): what Fast DDS costs to deliver the same
      // samples to the same readers when nothing is done with them.
      auto r = p.reader_in<T, PubSub>(
          vehicle, topic_name, kind, [](const T&) { g_discarded.fetch_add(1, std::memory_order_relaxed); }, err);
      if (!r) return nullptr;
      return std::make_unique<TypedSubscription<T, PubSub>>(p, std::move(r));
    }
    auto ps = std::make_shared<PubSub>();
    auto payload = std::make_shared<SerializedPayload_t>(ps->m_typeSize);
    auto r = p.reader_with_info_in<T, PubSub>(
        vehicle, topic_name, kind,
        [ps, payload, sink = std::move(sink)](const T& s, const eprosima::fastdds::dds::SampleInfo& info) {
          const uint64_t t0 = steady_ns();
          auto* data = const_cast<T*>(&s);
          const uint32_t need = ps->getSerializedSizeProvider(data)();
          if (payload->max_size < need) payload->reserve(need);
          payload->length = 0;
          payload->pos = 0;
          SampleMeta meta;
          meta.stamp_ns = s.stamp_ns();
          const auto& guid = info.sample_identity.writer_guid();
          std::memcpy(meta.writer.data(), guid.guidPrefix.value, 12);
          std::memcpy(meta.writer.data() + 12, guid.entityId.value, 4);
          meta.dds_seq = info.sample_identity.sequence_number().to64long();
          if constexpr (requires { s.step(); }) meta.step = static_cast<int64_t>(s.step());
          if (ps->serialize(data, payload.get())) sink(meta, payload->data, payload->length);
          g_listener_busy_ns.fetch_add(steady_ns() - t0, std::memory_order_relaxed);
        },
        err);
    if (!r) return nullptr;
    return std::make_unique<TypedSubscription<T, PubSub>>(p, std::move(r));
  };
  t.decode = [](const uint8_t* data, size_t size, Columns& out) {
    if (size < 4 || size > UINT32_MAX) return false;
    PubSub ps;
    SerializedPayload_t payload(static_cast<uint32_t>(size));
    std::memcpy(payload.data, data, size);
    payload.length = static_cast<uint32_t>(size);
    T m;
    try {
      if (!ps.deserialize(&payload, &m)) return false;
    } catch (...) {
      return false;  // Fast CDR throws on a payload shorter than the type
    }
    columns(m, Row{out});
    return true;
  };
  return t;
}

}  // namespace

const std::vector<TopicType>& topic_table() {
  namespace topic = flight::dds::topic;
  // QoS per topic mirrors the writers in flightd, flight-sim, flight-mocap, flight-estimator and flight-ground.
  static const std::vector<TopicType> table = {
      make<fm::ImuSample, fm::ImuSamplePubSubType>(topic::imu_sample, "ImuSample", QosKind::sensor, QosKind::lockstep, true),
      make<fm::MocapPose, fm::MocapPosePubSubType>(topic::mocap_pose, "MocapPose", QosKind::sensor, QosKind::lockstep, true),
      make<fm::StateEstimate, fm::StateEstimatePubSubType>(topic::state_estimate, "StateEstimate", QosKind::sensor,
                                                           QosKind::lockstep, true),
      make<fm::Setpoint, fm::SetpointPubSubType>(topic::setpoint, "Setpoint", QosKind::sensor, QosKind::lockstep, true),
      make<fm::PlantTruth, fm::PlantTruthPubSubType>(topic::plant_truth, "PlantTruth", QosKind::sensor, QosKind::lockstep, true),
      make<fm::ActuatorCommand, fm::ActuatorCommandPubSubType>(topic::actuator_command, "ActuatorCommand",
                                                               QosKind::command, QosKind::lockstep, true),
      make<fm::MotorFeedback, fm::MotorFeedbackPubSubType>(topic::motor_feedback, "MotorFeedback", QosKind::sensor,
                                                           QosKind::sensor),
      make<fm::ControlRequest, fm::ControlRequestPubSubType>(topic::control_request, "ControlRequest", QosKind::request,
                                                             QosKind::request),
      make<fm::ControlReply, fm::ControlReplyPubSubType>(topic::control_reply, "ControlReply", QosKind::request,
                                                         QosKind::request),
      make<fm::ControllerStatus, fm::ControllerStatusPubSubType>(topic::controller_status, "ControllerStatus",
                                                                 QosKind::command, QosKind::command),
      make<fm::GroundSetpoint, fm::GroundSetpointPubSubType>(topic::ground_setpoint, "GroundSetpoint", QosKind::sensor,
                                                             QosKind::lockstep, true),
  };
  return table;
}

uint64_t listener_busy_ns() { return g_listener_busy_ns.load(std::memory_order_relaxed); }
uint64_t discarded_samples() { return g_discarded.load(std::memory_order_relaxed); }

const TopicType* find_topic(const std::string& topic) {
  const std::string base = dds::topic::split_scoped(topic).topic;
  for (const auto& t : topic_table())
    if (t.topic == base) return &t;
  return nullptr;
}

}  // namespace flight::recorder
