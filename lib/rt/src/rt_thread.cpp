#include "flight/rt/rt_thread.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <pthread.h>
#include <sched.h>
#include <malloc.h>
#include <sys/mman.h>

#include <cstdlib>

namespace flight::rt {

RtResult configure_sched_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (rc != 0)
    return {false, std::string("SCHED_FIFO priority ") + std::to_string(priority) +
                       " refused (" + std::strerror(rc) + "); running SCHED_OTHER"};
  return {true, "SCHED_FIFO priority " + std::to_string(priority)};
}

RtResult lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    return {false, std::string("mlockall failed (") + std::strerror(errno) + "); pages may fault in the loop"};
  return {true, "memory locked"};
}

RtResult set_thread_affinity(int cpu) {
  if (cpu < 0) return {true, "no CPU affinity requested"};
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc != 0) return {false, "CPU affinity " + std::to_string(cpu) + " refused (" + std::strerror(rc) + ")"};
  return {true, "pinned to CPU " + std::to_string(cpu)};
}

void prefault_stack(size_t bytes) {
  // Touch the stack now so that the first cycles do not take page faults.
  volatile unsigned char* buf = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (size_t i = 0; i < bytes; i += 4096) buf[i] = 0;
}

void prefault_heap(size_t bytes) {
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  auto* p = static_cast<volatile unsigned char*>(std::malloc(bytes));
  if (!p) return;
  for (size_t i = 0; i < bytes; i += 4096) p[i] = 0;
  std::free(const_cast<unsigned char*>(p));
}

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until_ns(int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = deadline_ns / 1'000'000'000;
  ts.tv_nsec = deadline_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace flight::rt
