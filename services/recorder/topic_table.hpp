#pragma once
// Every topic the recorder knows: its IDL type, the QoS its writers use in each time mode (a
// reader must not ask for more than the writer offers, or it never matches), how to subscribe to
// it as raw CDR, and how to decode a payload into named CSV columns.
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "flight/dds/participant.hpp"

namespace flight::recorder {

// Where a sample came from: its stamp_ns, its DDS writer and that writer's sequence number, and
// its lockstep step (-1: the type has none).
struct SampleMeta {
  uint64_t stamp_ns = 0;
  std::array<uint8_t, 16> writer{};
  uint64_t dds_seq = 0;
  int64_t step = -1;
};

// Called on a DDS listener thread with the sample's origin and its CDR payload (encapsulation
// header included: the bytes Fast DDS puts on the wire).
using RawSink = std::function<void(const SampleMeta& meta, const uint8_t* data, size_t size)>;

class Subscription {
 public:
  virtual ~Subscription() = default;
  // Waits up to `limit` until the sink has had every sample the reader holds; returns how many
  // it has not.
  virtual uint64_t drain(std::chrono::milliseconds limit) = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual int matched() const = 0;
};

struct Columns {
  std::vector<std::string> names, values;
};

struct TopicType {
  std::string topic;        // flight/imu_sample
  std::string type;         // ImuSample (the IDL file's name)
  std::string schema_name;  // flight::msg::ImuSample
  dds::QosKind realtime_qos, lockstep_qos;
  // In lockstep its writer sends one message per step, numbered by `step`: a step missing
  // between two is a message lost even where DDS numbered nothing.
  bool one_per_step = false;
  // Subscribes to the topic in vehicle namespace `vehicle` ("" : none). An empty sink takes the
  // samples and drops them (counted in discarded_samples()).
  std::function<std::unique_ptr<Subscription>(dds::Participant&, const std::string& vehicle, dds::QosKind, RawSink,
                                              std::string& err)>
      subscribe;
  // Deserializes with the generated type; false when the payload does not decode.
  std::function<bool(const uint8_t* data, size_t size, Columns& out)> decode;
};

const std::vector<TopicType>& topic_table();
// Wall time spent inside the recorder's listener callbacks (serializing a sample and queueing
// it), summed over every subscription: the recorder's own share of its listener threads' CPU,
// the rest being Fast DDS's receive path.
uint64_t listener_busy_ns();
// Samples taken and dropped by subscriptions with an empty sink.
uint64_t discarded_samples();
// The topic of `topic`'s type, in any vehicle namespace ("v1/flight/x" finds flight/x); null if
// this build has no such topic.
const TopicType* find_topic(const std::string& topic);

}  // namespace flight::recorder
