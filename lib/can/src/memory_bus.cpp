#include "flight/can/memory_bus.hpp"

#include <chrono>

#include "port_util.hpp"

namespace flight::can {

struct MemoryBus::State {
  struct Queue {
    std::deque<CanFrame> frames;
    PortCounters counters;
    bool open = true;
  };
  std::mutex m;
  std::condition_variable cv;
  size_t queue_frames;
  std::vector<std::shared_ptr<Queue>> queues;
  std::vector<CanFrame> tap;
};

namespace {
class MemoryPort final : public CanPort {
 public:
  MemoryPort(std::shared_ptr<MemoryBus::State> s, std::shared_ptr<MemoryBus::State::Queue> q, std::string name)
      : s_(std::move(s)), q_(std::move(q)), name_(std::move(name)) {}
  ~MemoryPort() override {
    std::lock_guard<std::mutex> l(s_->m);
    q_->open = false;
  }
  bool send(const CanFrame& f, std::string* err) override {
    if (f.len > 8) {
      if (err) *err = "frame longer than 8 bytes";
      std::lock_guard<std::mutex> l(s_->m);
      ++q_->counters.send_errors;
      return false;
    }
    {
      std::lock_guard<std::mutex> l(s_->m);
      CanFrame g = f;
      g.stamp_ns = detail::monotonic_ns();
      s_->tap.push_back(g);
      for (auto& q : s_->queues) {
        if (q == q_ || !q->open) continue;
        if (q->frames.size() >= s_->queue_frames) {
          q->frames.pop_front();
          ++q->counters.overruns;
        }
        q->frames.push_back(g);
      }
      ++q_->counters.sent;
    }
    s_->cv.notify_all();
    return true;
  }
  int receive(CanFrame& f, int timeout_ms, std::string*) override {
    std::unique_lock<std::mutex> l(s_->m);
    if (!s_->cv.wait_for(l, std::chrono::milliseconds(timeout_ms), [&] { return !q_->frames.empty(); })) return 0;
    f = q_->frames.front();
    q_->frames.pop_front();
    ++q_->counters.received;
    return 1;
  }
  PortCounters counters() const override {
    std::lock_guard<std::mutex> l(s_->m);
    return q_->counters;
  }
  std::string name() const override { return name_; }

 private:
  std::shared_ptr<MemoryBus::State> s_;
  std::shared_ptr<MemoryBus::State::Queue> q_;
  std::string name_;
};
}  // namespace

MemoryBus::MemoryBus(size_t queue_frames) : state_(std::make_shared<State>()) { state_->queue_frames = queue_frames; }

std::unique_ptr<CanPort> MemoryBus::open_port(const std::string& name) {
  auto q = std::make_shared<State::Queue>();
  std::lock_guard<std::mutex> l(state_->m);
  state_->queues.push_back(q);
  return std::make_unique<MemoryPort>(state_, q, name);
}

std::vector<CanFrame> MemoryBus::tap() const {
  std::lock_guard<std::mutex> l(state_->m);
  return state_->tap;
}

}  // namespace flight::can
