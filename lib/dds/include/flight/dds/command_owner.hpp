#pragma once
// One vehicle, one controller, on the receiving side: the motors (flight-sim, flight-motors) obey
// the commands of one flightd only. Each flightd stamps its ActuatorCommands with its random
// `controller_id`; the first one heard owns the motors for as long as it keeps commanding, and
// another one's commands are dropped until the owner has been silent for the lease (then the
// owner is gone, a flightd restarted after a crash, say, and the next one takes over).
// Time is the commands' own stamps, so that the rule is the same in real time and in lockstep.
// flightd itself stands down when it hears another one's status (flightd_main.cpp); this is the
// motors' half, for the moments before that and for a controller that would not stand down.
#include <cstdint>

namespace flight::dds {

class CommandOwner {
 public:
  explicit CommandOwner(int64_t lease_ns = 500'000'000) : lease_ns_(lease_ns) {}

  // True when the command of controller `id` stamped `stamp_ns` is to be obeyed. id 0 (a writer
  // that does not say who it is) is obeyed only while no identified controller owns the motors.
  bool accept(uint64_t id, int64_t stamp_ns) {
    if (id == 0) {
      if (owner_ == 0) return true;
      ++rejected_;
      return false;
    }
    const bool lapsed = owner_ != 0 && stamp_ns - owner_stamp_ns_ > lease_ns_;
    if (owner_ == 0 || lapsed) {
      if (owner_ != 0) ++handovers_;
      owner_ = id;
      owner_stamp_ns_ = stamp_ns;
      return true;
    }
    if (id != owner_) {
      ++rejected_;
      return false;
    }
    if (stamp_ns > owner_stamp_ns_) owner_stamp_ns_ = stamp_ns;
    return true;
  }
  [[nodiscard]] uint64_t owner() const { return owner_; }
  [[nodiscard]] uint64_t rejected() const { return rejected_; }   // commands of another controller dropped
  [[nodiscard]] uint64_t handovers() const { return handovers_; } // owners that lapsed and were replaced

 private:
  int64_t lease_ns_;
  uint64_t owner_ = 0;
  int64_t owner_stamp_ns_ = 0;
  uint64_t rejected_ = 0, handovers_ = 0;
};

}  // namespace flight::dds
