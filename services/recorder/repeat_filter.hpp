#pragma once
// Drops an exact repeat of a message already recorded on its channel. In lockstep the simulator
// sends a step again when its command is late, and mocap, the estimator and flightd answer it
// with the answer they already gave: byte for byte the same payloads (same step, seq and stamp).
// Recording them twice would put a step twice in the file. A payload equal to one of the last
// few on its channel is such a repeat: every writer numbers or stamps its messages, so no two
// distinct messages are equal.
//
// Owned by the writer thread. The payloads are kept by swapping buffers with the sample just
// written, so remembering them copies nothing.
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

namespace flight::recorder {

class RepeatFilter {
 public:
  // A repeat arrives right after the original (the flight waits for it), so a short window is
  // enough; it only has to cover what else its writer may have sent on the channel meanwhile.
  static constexpr size_t kWindow = 4;

  explicit RepeatFilter(size_t channels) : recent_(channels) {}

  [[nodiscard]] bool is_repeat(uint16_t channel, const std::vector<uint8_t>& data) const {
    if (channel >= recent_.size()) return false;
    for (const auto& p : recent_[channel].slots)
      if (p.size() == data.size() && !p.empty() && std::memcmp(p.data(), data.data(), p.size()) == 0) return true;
    return false;
  }
  // Remembers a recorded payload; data gets back the oldest remembered buffer (to be freed or reused).
  void remember(uint16_t channel, std::vector<uint8_t>& data) {
    if (channel >= recent_.size()) return;
    auto& r = recent_[channel];
    r.slots[r.next].swap(data);
    r.next = (r.next + 1) % kWindow;
  }

 private:
  struct Recent {
    std::array<std::vector<uint8_t>, kWindow> slots;
    size_t next = 0;
  };
  std::vector<Recent> recent_;
};

}  // namespace flight::recorder
