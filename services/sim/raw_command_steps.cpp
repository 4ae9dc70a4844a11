#include "raw_command_steps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "flight/can/messages.hpp"
#include "flight/can/transfer.hpp"

namespace flight::sim {

void RawCommandSteps::put(const RawCommandTransfer& t) {
  {
    std::lock_guard<std::mutex> l(m_);
    const uint64_t index = received_++;
    if (!broken_.empty()) return;
    if (source_ < 0) source_ = t.source;
    const auto expected_tid = static_cast<uint8_t>(index & can::kTailTransferIdMask);
    if (t.source != source_) {
      broken_ = fmt::format("RawCommand from node {} as well as from node {}: only one sender can answer the steps",
                            t.source, source_);
    } else if (t.transfer_id != expected_tid) {
      const int lost = (t.transfer_id - expected_tid + 32) % 32;
      broken_ = fmt::format(
          "RawCommand transfer ID {} arrived where {} (transfer {}, the answer to step {}) was due: {} transfer(s) "
          "lost on the bus, or flight-motors started again",
          t.transfer_id, expected_tid, index + 1, index, lost);
    } else {
      pending_.push_back(t);
    }
  }
  cv_.notify_all();
}

RawCommandSteps::Result RawCommandSteps::take(uint64_t step, std::chrono::milliseconds timeout, RawCommandTransfer& out,
                                              std::string& why) {
  std::unique_lock<std::mutex> l(m_);
  if (broken_.empty() && step != taken_)
    broken_ = fmt::format("asked for the answer to step {} when step {} was next", step, taken_);
  cv_.wait_for(l, timeout, [&] { return !pending_.empty() || !broken_.empty() || closed_; });
  if (broken_.empty() && !pending_.empty()) {
    out = pending_.front();
    pending_.pop_front();
    ++taken_;
    // Step `step` + 1 has not been published yet, so nothing can answer it yet.
    if (!pending_.empty())
      broken_ = fmt::format("RawCommand transfer {} arrived before step {} was published: sent out of turn", taken_ + 1,
                            taken_);
    else
      return Result::ok;
  }
  if (!broken_.empty()) {
    why = broken_;
    return Result::broken;
  }
  return Result::timeout;
}

uint64_t RawCommandSteps::received() const {
  std::lock_guard<std::mutex> l(m_);
  return received_;
}

void RawCommandSteps::close() {
  {
    std::lock_guard<std::mutex> l(m_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::array<int, kMaxEscs> raw_for(const can::EscCalibration& cal, bool armed, const double* w, int count, int escs) {
  std::array<int, kMaxEscs> raw{};
  for (int i = 0; i < escs && i < kMaxEscs; ++i) {
    if (!armed || i >= count || !std::isfinite(w[i])) continue;
    raw[i] = std::clamp(cal.to_raw(std::clamp(w[i], 0.0, cal.max_speed())), 0, can::dronecan::kRawCommandMax);
  }
  return raw;
}

std::string compare_answer(const RawCommandTransfer& t, const std::array<int, kMaxEscs>& expected, int escs, uint64_t step) {
  for (int i = 0; i < escs && i < kMaxEscs; ++i)
    if (std::abs(t.raw[i] - expected[i]) > 1)
      return fmt::format(
          "RawCommand transfer {} (transfer ID {}) does not answer step {}: ESC {} got raw {}, the step's "
          "ActuatorCommand asks for {}",
          step + 1, t.transfer_id, step, i, t.raw[i], expected[i]);
  return "";
}

}  // namespace flight::sim
