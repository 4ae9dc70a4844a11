#pragma once
// Missions (deploy/missions/*.yaml) as data: a list of timed items, each giving a position
// reference as a function of time. flightd evaluates it in its loop (no allocation after load);
// flight-sitl reads the same file to name the phases in its summary.
//
//   name: default
//   items:
//     - {type: takeoff, altitude_m: 1.0, climb_mps: 0.5, duration_s: 5}
//     - {type: hover, duration_s: 10}
//     - {type: goto, name: step, position_m: [1, 0, 1], duration_s: 8}   # a step of the reference
//     - {type: waypoints, name: square, points: [[1,1,1],[0,1,1],[0,0,1]], segment_s: 5}
//     - {type: circle, radius_m: 0.5, period_s: 4, laps: 2}  # a circle through the current point
//     - {type: land, descent_mps: 0.4, duration_s: 8}
//
// Any item may carry `swap: NAME` (and `swap_params: FILE`): flightd hot-swaps to that controller
// plugin when the item starts, or `swap_after_s` into it (it loads and vets it before the
// mission begins).
// Every item has an optional `name` (default: its type) and `yaw_rad`. Positions are world ENU,
// absolute; takeoff climbs above the point where the mission starts.
#include <array>
#include <string>
#include <vector>

namespace flight::mission {

enum class ItemType { takeoff, hover, go_to, waypoints, land, circle };

struct Item {
  ItemType type = ItemType::hover;
  std::string name;
  double duration_s = 0.0;
  double yaw_rad = 0.0;
  double altitude_m = 1.0;   // takeoff
  double climb_mps = 0.5;    // takeoff
  double descent_mps = 0.4;  // land
  std::array<double, 3> position_m{};  // goto
  std::vector<std::array<double, 3>> points;  // waypoints
  double segment_s = 4.0;    // waypoints: time at each point
  double radius_m = 0.5;     // circle, counter-clockwise seen from above, starting and ending at rest
  double period_s = 4.0;     // circle: one lap at full speed (also the speed-up and slow-down time)
  int laps = 1;              // circle
  std::string swap;          // controller plugin (name or path) to swap to at the item's start
  std::string swap_params;   // its params file (empty: the plugin's defaults)
  double swap_after_s = 0.0; // the swap starts this long into the item (e.g. mid-circle)
  double start_s = 0.0;      // filled by load: start time within the mission
};

struct Reference {
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  std::array<double, 3> acceleration_mps2{};
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;  // the 2-DOF helicopter's pitch reference (nose up); 0 for multirotors
  int phase = -1;       // index of the item, -1 before/after
  bool landing = false; // the land item is active: the daemon disarms on touch-down
  bool finished = false;
};

class Mission {
 public:
  // Returns an empty string on success, otherwise what is wrong.
  static std::string load(const std::string& path, Mission& out);
  static std::string parse(const std::string& yaml_text, Mission& out);

  // t_s: seconds since the mission started; origin: position where it started.
  [[nodiscard]] Reference reference(double t_s, const std::array<double, 3>& origin) const;
  [[nodiscard]] double duration_s() const;
  [[nodiscard]] const std::vector<Item>& items() const { return items_; }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<Item> items_;
};

}  // namespace flight::mission
