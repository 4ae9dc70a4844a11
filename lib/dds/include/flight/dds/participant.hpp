#pragma once
// One Fast DDS participant per process and typed writers/readers on it, after the shape of Fast
// DDS's own examples (participant -> type -> topic -> writer/reader, each checked) but with
// factories that return an error text instead of throwing, and one owner that tears down.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "flight/dds/qos.hpp"
#include "flight/dds/topics.hpp"

namespace flight::dds {

// Domain id: FLIGHT_DOMAIN_ID from the environment when set (so tests side by side never talk
// to each other), else the configured value.
int domain_id(int configured);

// The vehicle namespace of this process: FLIGHT_VEHICLE from the environment, or "" (none). See
// topics.hpp for what it does and why it is a topic prefix.
std::string vehicle_namespace();

class Participant;

// Real-time delivery for the processes on the sensor path (flight-mocap, flight-estimator): Fast
// DDS 2.9 has no setting for the scheduling of its receive threads, and which thread delivers a
// reader's samples (shared memory, UDP or data sharing) is its business. So the thread that
// delivers a sample makes itself SCHED_FIFO the first time it does. Never used in flightd, whose
// DDS threads stay SCHED_OTHER so that nothing but the control thread competes with it.
struct DeliveryPriority {
  int priority = 0;  // 0: leave the threads as Fast DDS made them
  // Told once per thread promoted: whether it worked and what it got.
  std::function<void(bool ok, const std::string& message)> report;
};
// Promotes the calling thread once (a thread_local flag); cheap after the first call.
void promote_delivery_thread(const DeliveryPriority& d);
// Called before Participant::create on the thread that creates it: that thread SCHED_FIFO at
// d.priority, so that every thread Fast DDS starts from it (events, discovery, shared-memory
// listeners, flow controllers) inherits the policy. Promoting only the delivery threads left the
// others SCHED_OTHER; under a CPU load of 8 they held the locks a real-time thread then waited
// on (a 98 ms stall of the simulator's step loop, "estimate stale" in 3 of 10 loaded flights).
void run_process_in_real_time(const DeliveryPriority& d);

template <typename T>
class Writer {
 public:
  bool write(const T& sample) {
    return writer_->write(const_cast<T*>(&sample));
  }
  // Readers currently matched.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  eprosima::fastdds::dds::DataWriter* raw() { return writer_; }

 private:
  friend class Participant;
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  eprosima::fastdds::dds::DataWriter* writer_;
};

// Calls on_sample(sample) on Fast DDS's listener thread for every valid sample received.
template <typename T>
class Reader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&)>;
  // With the sample's SampleInfo: its writer's GUID and sequence number (the recorder's gaps).
  using InfoCallback = std::function<void(const T&, const eprosima::fastdds::dds::SampleInfo&)>;
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    if (delivery_ && delivery_->priority > 0) promote_delivery_thread(*delivery_);
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (info_callback_) info_callback_(sample_, info);
      else callback_(sample_);
    }
  }
  // Waits, up to `limit`, until the listener has taken every sample the reader holds; returns
  // how many it had not. A reader is deleted with its history: what its writers handed over
  // (and were told had arrived) but a busy listener had not yet delivered would go with it.
  // Taken by the listener, not here: Fast DDS calls it holding the reader's lock, so a second
  // taker would have to order its own lock against that one.
  uint64_t drain(std::chrono::milliseconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    uint64_t left = 0;
    while (reader_ && (left = reader_->get_unread_count()) > 0 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return left;
  }

 private:
  friend class Participant;
  explicit Reader(Callback cb) : callback_(std::move(cb)) {}
  explicit Reader(InfoCallback cb) : info_callback_(std::move(cb)) {}
  Callback callback_;
  InfoCallback info_callback_;
  T sample_{};
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  const DeliveryPriority* delivery_ = nullptr;  // the participant's; it outlives its readers
};

class Participant {
 public:
  // name appears in discovery (e.g. "flightd"). Returns nullptr and fills err on failure, also
  // when FLIGHT_VEHICLE is set to something that is not a vehicle name.
  static std::unique_ptr<Participant> create(int domain, const std::string& name, std::string& err);
  // Waits up to drain_limit(), all writers together, for the readers to acknowledge what was
  // written, then deletes every entity.
  ~Participant();
  static constexpr std::chrono::milliseconds kDrainLimit{1500};
  // kDrainLimit, or FLIGHT_DDS_DRAIN_S seconds (0..600) when set: a launcher whose recorder must
  // get everything (flight-sitl --record) gives its publishers as long as a loaded recorder needs.
  static std::chrono::milliseconds drain_limit();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // PubSub is the fastddsgen-generated TopicDataType of T. `topic` is a name of topics.hpp; it
  // is put in this process's vehicle namespace (FLIGHT_VEHICLE), the one place where that happens.
  template <typename T, typename PubSub>
  std::unique_ptr<Writer<T>> writer(const std::string& topic, QosKind kind, std::string& err) {
    return writer_in<T, PubSub>(vehicle_, topic, kind, err);
  }
  template <typename T, typename PubSub>
  std::unique_ptr<Reader<T>> reader(const std::string& topic, QosKind kind, typename Reader<T>::Callback cb,
                                    std::string& err) {
    return reader_in<T, PubSub>(vehicle_, topic, kind, std::move(cb), err);
  }

  // The same in the namespace of another vehicle ("" : none), for a process that serves several
  // (flight-sim's world, flight-sitl, flight-ground relaying one vehicle's state to another).
  template <typename T, typename PubSub>
  std::unique_ptr<Writer<T>> writer_in(const std::string& vehicle, const std::string& base, QosKind kind, std::string& err) {
    const std::string topic = topic::scoped(vehicle, base);
    auto* t = topic_for<PubSub>(topic, err);
    if (!t) return nullptr;
    auto* w = publisher_->create_datawriter(t, writer_qos(kind));
    if (!w) {
      err = "cannot create a writer on " + topic + denied_hint("publish");
      return nullptr;
    }
    return std::unique_ptr<Writer<T>>(new Writer<T>(w));
  }

  template <typename T, typename PubSub>
  std::unique_ptr<Reader<T>> reader_in(const std::string& vehicle, const std::string& base, QosKind kind,
                                       typename Reader<T>::Callback cb, std::string& err) {
    return make_reader<T, PubSub>(vehicle, base, kind, std::unique_ptr<Reader<T>>(new Reader<T>(std::move(cb))), err);
  }
  template <typename T, typename PubSub>
  std::unique_ptr<Reader<T>> reader_with_info_in(const std::string& vehicle, const std::string& base, QosKind kind,
                                                 typename Reader<T>::InfoCallback cb, std::string& err) {
    return make_reader<T, PubSub>(vehicle, base, kind, std::unique_ptr<Reader<T>>(new Reader<T>(std::move(cb))), err);
  }

  // Detach a reader before its object is destroyed so that no callback runs on a dead object.
  template <typename T>
  void close(std::unique_ptr<Reader<T>>& r) {
    if (r && r->reader_) subscriber_->delete_datareader(r->reader_);
    r.reset();
  }
  template <typename T>
  void close(std::unique_ptr<Writer<T>>& w) {
    if (w) publisher_->delete_datawriter(w->writer_);
    w.reset();
  }

  [[nodiscard]] int domain() const { return domain_; }
  // SCHED_FIFO for the threads that deliver this participant's samples (DeliveryPriority, above).
  // Call it before creating the readers: their listener threads read it unsynchronised.
  void set_delivery_priority(DeliveryPriority d) { delivery_ = std::move(d); }
  // What the sensor path's processes do with --rt-priority N: the delivery threads at N and the
  // process's memory locked (mlockall), each outcome told to d.report.
  void deliver_in_real_time(DeliveryPriority d);
  // This process's vehicle namespace ("" : none).
  [[nodiscard]] const std::string& vehicle() const { return vehicle_; }
  // The DDS-Security identity this participant authenticated as; empty when security is off.
  [[nodiscard]] const std::string& secure_identity() const { return secure_identity_; }

 private:
  Participant() = default;
  template <typename T, typename PubSub>
  std::unique_ptr<Reader<T>> make_reader(const std::string& vehicle, const std::string& base, QosKind kind,
                                         std::unique_ptr<Reader<T>> rd, std::string& err) {
    const std::string topic = topic::scoped(vehicle, base);
    auto* t = topic_for<PubSub>(topic, err);
    if (!t) return nullptr;
    rd->delivery_ = &delivery_;
    rd->reader_ = subscriber_->create_datareader(t, reader_qos(kind), rd.get());
    if (!rd->reader_) {
      err = "cannot create a reader on " + topic + denied_hint("subscribe");
      return nullptr;
    }
    return rd;
  }
  template <typename PubSub>
  eprosima::fastdds::dds::Topic* topic_for(const std::string& name, std::string& err) {
    if (auto* existing = participant_->find_topic(name, eprosima::fastrtps::Duration_t(0, 0))) return existing;
    eprosima::fastdds::dds::TypeSupport ts(new PubSub());
    if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK &&
        participant_->find_type(ts.get_type_name()).empty()) {
      err = "cannot register type " + ts.get_type_name();
      return nullptr;
    }
    auto* t = participant_->create_topic(name, ts.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (!t) err = "cannot create topic " + name;
    return t;
  }

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  int domain_ = 0;
  DeliveryPriority delivery_;
  std::string vehicle_;
  std::string secure_identity_;
  std::string denied_hint(const char* what) const {
    return secure_identity_.empty() ? std::string()
                                    : " (DDS-Security: identity '" + secure_identity_ + "' may not " + what + " it?)";
  }
};

}  // namespace flight::dds
