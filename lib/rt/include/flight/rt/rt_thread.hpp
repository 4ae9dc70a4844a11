#pragma once
// Real-time setup for the calling thread, after realtime_tools' helpers: each returns ok plus a
// message so that the caller can say once, clearly, what it could not get (no CAP_SYS_NICE in a
// container, no RLIMIT_MEMLOCK) and carry on with SCHED_OTHER.
#include <cstdint>
#include <string>

namespace flight::rt {

struct RtResult {
  bool ok;
  std::string message;
};

RtResult configure_sched_fifo(int priority);
RtResult lock_memory();                 // mlockall(MCL_CURRENT | MCL_FUTURE)
RtResult set_thread_affinity(int cpu);  // cpu < 0: leave as is
void prefault_stack(size_t bytes = 256 * 1024);
// Keeps freed heap memory in the process (no trimming, no mmap for large blocks) and touches
// `bytes` of it, so that with mlockall a later allocation outside the loop takes no page fault.
void prefault_heap(size_t bytes = 8 * 1024 * 1024);

// CLOCK_MONOTONIC in ns, and absolute sleep to a deadline on it.
int64_t monotonic_ns();
void sleep_until_ns(int64_t deadline_ns);

}  // namespace flight::rt
