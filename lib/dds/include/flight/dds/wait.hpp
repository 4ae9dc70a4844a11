#pragma once
// Waiting for discovery: a process that publishes before its readers have matched loses what it
// sent (or, in lockstep, must rely on transient-local history). Returns false on timeout.
#include <atomic>
#include <chrono>
#include <thread>

namespace flight::dds {

template <typename Pred>
bool wait_until(Pred ready, std::chrono::milliseconds timeout, const std::atomic<bool>* stop = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline || (stop && stop->load())) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

}  // namespace flight::dds
