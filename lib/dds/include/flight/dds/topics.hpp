#pragma once
// Topic names (STYLE.md), one place for every process.
//
// Vehicle namespaces. Several vehicles on one DDS domain (a formation in one lockstep run, or a
// fleet on one network) keep their topics apart by a prefix: with FLIGHT_VEHICLE=NAME every
// process's Participant (participant.hpp) turns "flight/x" into "NAME/flight/x"; without it the
// names are exactly the ones below. A prefix and not a DDS partition, because
//  - DDS-Security grants by topic name (deploy/security/make-keys.sh --vehicle NAME writes
//    "NAME/flight/..."), so a vehicle's flightd can be allowed to write its own
//    actuator_command and nobody else's; Fast DDS 2.9's permissions plugin does not check
//    partitions at all, so partitions would leave every vehicle able to drive every other;
//  - the vehicle is visible wherever the topic is: in an MCAP recording, in `fastdds discovery`
//    listings, in a log line, without decoding QoS;
//  - one process that serves several vehicles (flight-sim's world, flight-sitl, a relay in
//    flight-ground) just names the topic (Participant::writer_in/reader_in) instead of keeping
//    one publisher and subscriber per partition.
#include <string>

namespace flight::dds::topic {
inline constexpr const char* imu_sample = "flight/imu_sample";
inline constexpr const char* mocap_pose = "flight/mocap_pose";
inline constexpr const char* state_estimate = "flight/state_estimate";
inline constexpr const char* setpoint = "flight/setpoint";
inline constexpr const char* plant_truth = "flight/plant_truth";
inline constexpr const char* actuator_command = "flight/actuator_command";
inline constexpr const char* motor_feedback = "flight/motor_feedback";
inline constexpr const char* control_request = "flight/control_request";
inline constexpr const char* control_reply = "flight/control_reply";
inline constexpr const char* controller_status = "flight/controller_status";
inline constexpr const char* ground_setpoint = "flight/ground_setpoint";

// The name of `topic` in vehicle namespace `vehicle` ("" : no namespace, the name unchanged).
inline std::string scoped(const std::string& vehicle, const std::string& topic) {
  return vehicle.empty() ? topic : vehicle + "/" + topic;
}

// The inverse, for names read back (a recording's channels): "v1/flight/x" -> {"v1", "flight/x"},
// "flight/x" -> {"", "flight/x"}. A name whose part before "flight/" is not one path element is
// not one of ours and comes back unchanged with no vehicle.
struct ScopedName {
  std::string vehicle, topic;
};
inline ScopedName split_scoped(const std::string& name) {
  if (name.rfind("flight/", 0) == 0) return {"", name};
  const auto slash = name.find('/');
  if (slash == std::string::npos || slash == 0 || name.compare(slash + 1, 7, "flight/") != 0) return {"", name};
  return {name.substr(0, slash), name.substr(slash + 1)};
}
}  // namespace flight::dds::topic

namespace flight::dds {
// "" when `name` may be a vehicle namespace (1..32 of [A-Za-z0-9_-], not starting with '-'),
// else why not.
std::string check_vehicle_name(const std::string& name);
// The namespace of vehicle i of a formation that flight-sim and flight-sitl start: "v0", "v1", ...
inline std::string formation_vehicle(int i) { return "v" + std::to_string(i); }
}  // namespace flight::dds
