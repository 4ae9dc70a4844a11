#include "flight/dds/participant.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include "flight/dds/security.hpp"
#include "flight/rt/rt_thread.hpp"

namespace flight::dds {

using namespace eprosima::fastdds::dds;

int domain_id(int configured) {
  if (const char* env = std::getenv("FLIGHT_DOMAIN_ID")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end != env && *end == '\0' && v >= 0 && v <= 232) return static_cast<int>(v);
  }
  return configured;
}

std::string vehicle_namespace() {
  const char* env = std::getenv("FLIGHT_VEHICLE");
  return env ? std::string(env) : std::string();
}

void promote_delivery_thread(const DeliveryPriority& d) {
  thread_local bool tried = false;
  if (tried) return;
  tried = true;
  const auto r = rt::configure_sched_fifo(d.priority);
  if (d.report) d.report(r.ok, "DDS delivery thread " + std::to_string(gettid()) + ": " + r.message);
}

void run_process_in_real_time(const DeliveryPriority& d) {
  if (d.priority <= 0) return;
  const auto r = rt::configure_sched_fifo(d.priority);
  if (d.report) d.report(r.ok, "every thread of this process: " + r.message);
}

void Participant::deliver_in_real_time(DeliveryPriority d) {
  const auto locked = rt::lock_memory();
  if (d.report) d.report(locked.ok, locked.message);
  set_delivery_priority(std::move(d));
}

std::string check_vehicle_name(const std::string& name) {
  if (name.empty() || name.size() > 32) return "a vehicle name has 1 to 32 characters";
  if (name[0] == '-') return "a vehicle name does not start with '-'";
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return "a vehicle name is made of letters, digits, '_' and '-' ('" + name + "' is not)";
  return {};
}

std::unique_ptr<Participant> Participant::create(int domain, const std::string& name, std::string& err) {
  if (domain < 0 || domain > 232) {
    err = "DDS domain id " + std::to_string(domain) + " is outside 0..232";
    return nullptr;
  }
  std::unique_ptr<Participant> p(new Participant());
  p->domain_ = domain;
  p->vehicle_ = vehicle_namespace();
  if (!p->vehicle_.empty()) {
    if (auto e = check_vehicle_name(p->vehicle_); !e.empty()) {
      err = "FLIGHT_VEHICLE: " + e;
      return nullptr;
    }
  }
  DomainParticipantQos pq = PARTICIPANT_QOS_DEFAULT;
  pq.name(p->vehicle_.empty() ? name : p->vehicle_ + "/" + name);
  // FLIGHT_DDS_TRANSPORT=udp: UDPv4 only, without Fast DDS's shared-memory transport. The
  // shared-memory ports of a process that was stopped (SIGSTOP, a debugger, a starved VM) and then
  // killed can leave its peers unable to reach the process that replaces it; UDP has no such
  // shared state. The systemd units use it (flight.env); the default keeps both transports.
  if (const char* t = std::getenv("FLIGHT_DDS_TRANSPORT"); t && *t) {
    const std::string kind = t;
    if (kind == "udp") {
      pq.transport().use_builtin_transports = false;
      pq.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    } else if (kind != "default") {
      err = "FLIGHT_DDS_TRANSPORT is '" + kind + "'; it takes udp or default";
      return nullptr;
    }
  }
  SecuritySettings sec;
  if (!security_settings(name, sec, err)) return nullptr;
  for (const auto& [k, v] : sec.properties) pq.properties().properties().emplace_back(k, v);
  p->secure_identity_ = sec.enabled ? sec.identity : std::string();
  p->participant_ = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
  if (!p->participant_) {
    err = "cannot create a DDS participant on domain " + std::to_string(domain);
    if (sec.enabled)
      err += " with DDS-Security as '" + sec.identity +
             "' (a certificate not signed by the CA, expired, or permissions not signed by it?)";
    return nullptr;
  }
  p->publisher_ = p->participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  p->subscriber_ = p->participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!p->publisher_ || !p->subscriber_) {
    err = "cannot create a DDS publisher/subscriber";
    return nullptr;
  }
  return p;
}

std::chrono::milliseconds Participant::drain_limit() {
  const char* env = std::getenv("FLIGHT_DDS_DRAIN_S");
  if (!env || !*env) return kDrainLimit;
  char* end = nullptr;
  const double s = std::strtod(env, &end);
  if (*end != '\0' || !(s >= 0.0 && s <= 600.0)) return kDrainLimit;
  return std::chrono::milliseconds(static_cast<int64_t>(s * 1000.0));
}

Participant::~Participant() {
  if (participant_) {
    // The readers go first. A process's Reader objects (the listeners) usually die before its
    // participant does, and whatever arrives in the meantime would be handed to a freed
    // listener: with the wait below, flight-sim crashed that way on a command that flightd kept
    // sending again.
    if (subscriber_) subscriber_->delete_contained_entities();
    // A reliable writer deleted with samples its readers have not acknowledged takes them with
    // it: the recorder, a step behind the simulator when the flight ends, lost the last 0.14 s
    // of PlantTruth that way. So each writer first waits for its live readers, all of them
    // within one bound, so that a reader that died or hangs cannot hold up a shutdown.
    std::vector<DataWriter*> writers;
    if (publisher_) publisher_->get_datawriters(writers);
    const auto deadline = std::chrono::steady_clock::now() + drain_limit();
    for (DataWriter* w : writers) {
      const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<int32_t>(left.count() / 1000000000),
                                                                 static_cast<uint32_t>(left.count() % 1000000000)));
    }
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

}  // namespace flight::dds
