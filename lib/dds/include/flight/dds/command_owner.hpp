#pragma once
// One vehicle, one controller, on the receiving side: the motors (flight-sim, flight-motors) obey
// the commands of one flightd only. Each flightd stamps its ActuatorCommands with its random
// `controller_id`; the first one heard owns the motors for as long as it keeps commanding, and
// another one's commands are dropped until the owner has been silent for the lease (then the
// owner is gone, a flightd restarted after a crash, say, and the next one takes over).
// Time is the commands' own stamps, so that the rule is the same in real time and in lockstep,
// and also the receiver's clock: in lockstep the stamps are simulated time, which stands still
// while no command comes, so a dead owner's stamp alone would never lapse and a flightd
// restarted after it could never command the motors.
// flightd itself stands down when it hears another one's status (flightd_main.cpp); this is the
// motors' half, for the moments before that and for a controller that would not stand down.
#include <cstdint>

namespace flight::dds {

class CommandOwner {
 public:
  explicit CommandOwner(int64_t lease_ns = 500'000'000) : lease_ns_(lease_ns) {}

  // True when the command of controller `id` stamped `stamp_ns`, received at `received_ns` on
  // the receiver's CLOCK_MONOTONIC (-1: the stamps alone), is to be obeyed. id 0 (a writer that
  // does not say who it is) is obeyed only while no identified controller owns the motors.
  bool accept(uint64_t id, int64_t stamp_ns, int64_t received_ns = -1) {
    if (id == 0) {
      if (owner_ == 0) return true;
      ++rejected_;
      return false;
    }
    const bool silent = received_ns >= 0 && owner_received_ns_ >= 0 && received_ns - owner_received_ns_ > lease_ns_;
    const bool lapsed = owner_ != 0 && (stamp_ns - owner_stamp_ns_ > lease_ns_ || silent);
    if (owner_ == 0 || lapsed) {
      if (owner_ != 0) ++handovers_;
      owner_ = id;
      owner_stamp_ns_ = stamp_ns;
      owner_received_ns_ = received_ns;
      return true;
    }
    if (id != owner_) {
      ++rejected_;
      return false;
    }
    if (stamp_ns > owner_stamp_ns_) owner_stamp_ns_ = stamp_ns;
    if (received_ns > owner_received_ns_) owner_received_ns_ = received_ns;
    return true;
  }
  [[nodiscard]] uint64_t owner() const { return owner_; }
  [[nodiscard]] uint64_t rejected() const { return rejected_; }   // commands of another controller dropped
  [[nodiscard]] uint64_t handovers() const { return handovers_; } // owners that lapsed and were replaced

 private:
  int64_t lease_ns_;
  uint64_t owner_ = 0;
  int64_t owner_stamp_ns_ = 0;
  int64_t owner_received_ns_ = -1;
  uint64_t rejected_ = 0, handovers_ = 0;
};

}  // namespace flight::dds
