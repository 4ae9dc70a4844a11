#pragma once
#include <atomic>

namespace flight::dds {

// From now on SIGINT and SIGTERM set `stop` instead of ending the process. Every process calls
// it before it creates its participant: ended by a signal while Fast DDS builds the participant,
// a process leaves half-made shared-memory ports behind, and a later participant on the same
// domain can stall on them. A stop asked for during creation is honoured once it is done, by the
// loops that read `stop`, and the participant is torn down as at any other exit.
void stop_on_signals(std::atomic<bool>& stop);

}  // namespace flight::dds
