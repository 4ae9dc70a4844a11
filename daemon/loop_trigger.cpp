#include "loop_trigger.hpp"

#include <algorithm>

namespace flight::daemon {

EstimateTrigger::EstimateTrigger(int64_t period_ns) : period_ns_(period_ns) {}

void EstimateTrigger::start(int64_t now_ns) {
  last_cycle_ns_ = now_ns;
  slot_ns_ = now_ns + period_ns_;
  first_post_ns_ = first_mocap_post_ns_ = -1;
}

void EstimateTrigger::on_estimate(int64_t posted_ns, int64_t mocap_stamp_ns) {
  if (first_post_ns_ < 0) first_post_ns_ = posted_ns;
  if (mocap_stamp_ns > pending_mocap_ns_) pending_mocap_ns_ = mocap_stamp_ns;
  if (pending_mocap_ns_ > used_mocap_ns_ && first_mocap_post_ns_ < 0) first_mocap_post_ns_ = posted_ns;
}

EstimateTrigger::Due EstimateTrigger::next() const {
  if (first_mocap_post_ns_ >= 0) return {std::max(first_mocap_post_ns_, last_cycle_ns_ + min_spacing_ns()), Reason::mocap};
  if (first_post_ns_ >= 0) return {std::max(first_post_ns_, slot_ns_), Reason::estimate};
  return {slot_ns_ + timeout_ns(), Reason::timeout};
}

void EstimateTrigger::ran(const Due& due, int64_t woke_ns) {
  last_cycle_ns_ = woke_ns;
  if (due.reason == Reason::mocap) {
    slot_ns_ = woke_ns + period_ns_ + lag_ns();
  } else {
    // A cycle that ran late (a late estimate, a slow wake-up) moves the grid on rather than
    // leave a slot right behind it.
    slot_ns_ = std::max(slot_ns_ + period_ns_, woke_ns + min_spacing_ns());
  }
  used_mocap_ns_ = std::max(used_mocap_ns_, pending_mocap_ns_);
  first_post_ns_ = first_mocap_post_ns_ = -1;
}

}  // namespace flight::daemon
