#pragma once
// What follow mode does when the ground link goes quiet (failsafe.setpoint_loss). hover: hold the
// position where the loss was noticed, then land (DESIGN.md "Failures"). hold_last: keep flying
// the last reference, extrapolated with its velocity: seed 004's naive behaviour, kept to show
// how a vehicle flies away.
#include <cstdint>

namespace flight::daemon {

enum class SetpointLoss : uint8_t { hover, hold_last };

}  // namespace flight::daemon
