#pragma once
#include <atomic>

namespace flight::dds {

// From now on SIGINT and SIGTERM set `stop` instead of ending the process. Every process calls
// it before it creates its participant: ended by a signal while Fast DDS builds the participant,
// a process leaves half-made shared-memory ports behind, and a later participant on the same
// domain can stall on them. A stop asked for during creation is honoured once it is done, by the
// loops that read `stop`, and the participant is torn down as at any other exit.
//
// With FLIGHT_STOP_WITH_PARENT=PID in the environment (flight-sitl sets it for what it starts,
// the tests for theirs), the process also gets SIGTERM when its parent dies, and stops at once
// if PID is gone already. A launcher killed with SIGKILL (a test's timeout) used to leave its
// flight running on a DDS domain that its lease no longer held, for the next flight to share.
void stop_on_signals(std::atomic<bool>& stop);
inline constexpr const char* kStopWithParentEnv = "FLIGHT_STOP_WITH_PARENT";

}  // namespace flight::dds
