// An in-process CAN bus: every frame a port sends is queued at every other port, in send order.
// Each port's queue is bounded like a controller's receive FIFO: when it is full the oldest frame
// is lost and counted as an overrun. A tap records every frame for a test to inspect.
#pragma once
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "flight/can/bus.hpp"

namespace flight::can {

class MemoryBus {
 public:
  explicit MemoryBus(size_t queue_frames = 1024);
  std::unique_ptr<CanPort> open_port(const std::string& name = "mem");
  // Every frame sent so far, in bus order.
  std::vector<CanFrame> tap() const;

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace flight::can
