#pragma once
// Finds what one stream's reader never got. Every DDS writer numbers its samples 1, 2, 3 ...
// (SampleInfo's sample_identity), whatever the topic and the QoS, so a jump in a writer's number
// is a sample lost between that writer and the recorder: a best-effort sample dropped, a reader
// history that overflowed, a repair that never came. A lockstep stream also numbers its steps,
// one message per step, which catches a step its writer never managed to send (a write that
// timed out) although DDS numbered nothing.
//
// What no number can show is a stream's tail: a writer that stopped (or was killed) before its
// last samples reached the recorder. flight-sitl checks that against what it received itself.
//
// Fed by one listener thread at a time; stats() may be read from another.
#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <mutex>

namespace flight::recorder {

using WriterGuid = std::array<uint8_t, 16>;

struct GapStats {
  uint64_t samples = 0;  // seen, repeats included
  uint64_t gaps = 0;     // places where something is missing
  uint64_t lost = 0;     // samples (or steps) missing at them, all together
  uint64_t writers = 0;  // distinct DDS writers seen
  uint64_t first_gap_stamp_ns = 0;  // stamp of the sample after the first gap
};

class GapTracker {
 public:
  // dds_seq: the writer's sequence number; step: the message's lockstep step, or -1 if it has
  // none or its steps are not one per message.
  void see(const WriterGuid& writer, uint64_t dds_seq, int64_t step, uint64_t stamp_ns) {
    std::lock_guard<std::mutex> l(m_);
    ++stats_.samples;
    auto [it, first] = last_.try_emplace(writer, Last{dds_seq, step});
    if (first) {
      ++stats_.writers;
      return;
    }
    Last& last = it->second;
    // A step sent again comes with a new DDS number and an old step: neither is missing.
    const uint64_t by_seq = dds_seq > last.seq + 1 ? dds_seq - last.seq - 1 : 0;
    const uint64_t by_step = step >= 0 && last.step >= 0 && step > last.step + 1 ? static_cast<uint64_t>(step - last.step - 1) : 0;
    const uint64_t missing = std::max(by_seq, by_step);
    if (missing > 0) {
      if (stats_.gaps == 0) stats_.first_gap_stamp_ns = stamp_ns;
      ++stats_.gaps;
      stats_.lost += missing;
    }
    last.seq = std::max(last.seq, dds_seq);
    if (step > last.step) last.step = step;
  }
  // Samples the reader held but never delivered (a recorder stopped while far behind).
  void lose(uint64_t n) {
    if (n == 0) return;
    std::lock_guard<std::mutex> l(m_);
    ++stats_.gaps;
    stats_.lost += n;
  }
  [[nodiscard]] GapStats stats() const {
    std::lock_guard<std::mutex> l(m_);
    return stats_;
  }

 private:
  struct Last {
    uint64_t seq;
    int64_t step;
  };
  mutable std::mutex m_;
  std::map<WriterGuid, Last> last_;
  GapStats stats_;
};

}  // namespace flight::recorder
