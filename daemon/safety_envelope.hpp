#pragma once
// The safety envelope: limits that hold whatever controller flies, checked by flightd itself on
// the state estimate and on the controller's output, outside any plugin. A breach hands the
// vehicle to the fallback controller (fallback_controller.hpp), which holds, then lands.
//
// The fence is fixed in the world frame (a motion-capture room's coordinates), so that a mission
// can be checked against it when it is loaded, before anyone arms. PX4 measures its geofence from
// home (GF_MAX_HOR_DIST, GF_MAX_VER_DIST); indoors the room is the natural frame.
#include <array>
#include <cstddef>
#include <string>

#include "flight/mission/mission.hpp"
#include "flight/model/vehicle_model.hpp"

namespace flight::daemon {

enum class FenceShape { cylinder, box };

struct SafetyEnvelope {
  FenceShape shape = FenceShape::cylinder;
  // cylinder: |(x, y) - center| <= radius_m; box: min_m <= (x, y) <= max_m. Both: z <= max_altitude_m.
  std::array<double, 2> center_m{0.0, 0.0};
  double radius_m = 30.0;
  std::array<double, 2> min_m{-30.0, -30.0};
  std::array<double, 2> max_m{30.0, 30.0};
  double max_altitude_m = 15.0;
  double max_tilt_rad = 1.05;         // 60 degrees
  double max_speed_mps = 10.0;
  // (fastest - slowest rotor) / (max - min rotor speed), held this long: a controller that pins
  // rotors to opposite limits is not flying the vehicle. Aggressive but healthy flight stays well
  // below for longer than a few cycles.
  double max_rotor_spread = 0.9;
  double rotor_spread_s = 0.25;
  // An output this many times what the rotors can give (thrust, or a torque), this many cycles
  // in a row: a command no flight justifies (1e12 N of thrust is not a tuning choice).
  double max_output_ratio = 3.0;
  int max_unreachable_cycles = 10;
  // The fallback holds where the breach left it (brought back inside the fence) this long, then
  // lands at the landing rate.
  double fallback_hold_s = 2.0;
};

// The control loop's timing watchdog, on the active controller in every cycle (real time only:
// in lockstep the simulator waits for the loop, so slowness cannot lose the vehicle).
struct Watchdog {
  double step_budget = 0.5;   // share of the loop period one step() may take
  int max_slow_steps = 5;     // ... this many in a row: the fallback flies
  int max_overruns = 25;      // cycles late in a row (each once, whatever it skipped): the fallback flies
};

// Empty when the limits make sense, else what is wrong (named as in the config file).
std::string check_envelope(const SafetyEnvelope& e);
std::string check_watchdog(const Watchdog& w, double period_s);

// Empty when the position is inside the fence, else which limit it breaks (for the event text).
// Writes into buf (no allocation: the RT thread calls it).
const char* fence_breach(const SafetyEnvelope& e, const std::array<double, 3>& p, char* buf, size_t size);
// The nearest point inside the fence, `margin_m` in from its walls and ceiling.
std::array<double, 3> clamp_into_fence(const SafetyEnvelope& e, const std::array<double, 3>& p, double margin_m);
// Where a mission's reference leaves the fence, started from `origin` (the takeoff point): empty
// when it stays inside everywhere, else the time and position. Sampled every 20 ms of the mission,
// which catches a circle or a waypoint segment crossing a wall, not only the items' points.
// [rt]: no allocation when the mission stays inside (the core checks a mission when it starts).
const char* mission_outside_fence(const mission::Mission& m, const SafetyEnvelope& e, const std::array<double, 3>& origin,
                                  char* buf, size_t size);
// The part that does not depend on where the vehicle starts: the absolute positions of its goto
// and waypoints items. For a mission file at load, before anyone knows the takeoff point.
std::string mission_points_outside_fence(const mission::Mission& m, const SafetyEnvelope& e);

// Largest thrust (N) and torques (N m) the rotors can give: each row's reach with every rotor at
// its maximum speed, from the model's allocation.
std::array<double, 4> wrench_reach(const model::VehicleModel& m);

}  // namespace flight::daemon
