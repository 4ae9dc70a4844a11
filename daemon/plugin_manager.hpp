#pragma once
// flightd's plugin manager: the non-RT side of hot-swap. It owns every controller instance, and
// does all that may block or allocate: file checks, vetting in a child process, dlopen, create(),
// handing the instance to the RT thread, and destroying (and unloading) instances the RT thread
// gives back. The RT side is ControllerSwitch; the two talk through the ControlLoop's queues.
//
// Like ros2_control's controller_manager it loads, configures and switches controllers; unlike
// it, the switch is bumpless by construction, vetted out of process, and rolled back on its own.
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "control_loop.hpp"
#include "flight/mission/mission.hpp"
#include "plugin_loader.hpp"

namespace flight::daemon {

struct ManagerConfig {
  std::string plugin_dir;
  bool require_root_owned = false;
  std::string model_path;
  std::string vet_program;  // flight-plugin-vet
  double period_s = 0.002;
  double vet_timeout_s = 5.0;
  SwapPolicy policy;
};

struct SwapOutcome {
  bool ok = false;
  std::string message;  // "switched from A to B ..." or "refused: reason"
  SwapReport report;
};

// One swap as the manager keeps it: refused before it reached the loop (file checks, vetting,
// loading), or the loop's newest report on it (switched, then settled, rolled back or refused).
// JSON only at the edge (plugins_json).
struct SwapRecord {
  bool reached_loop = false;
  std::string requested;  // the name or path asked for
  std::string refusal;    // !reached_loop: why
  SwapReport report;      // reached_loop: the newest report
};
// "switched", or "refused: why", "rolled_back: why".
std::string swap_result_text(const SwapReport& r);

class PluginManager {
 public:
  using Done = std::function<void(const SwapOutcome&)>;
  PluginManager(const ManagerConfig& cfg, const model::VehicleModel& vehicle, ControlLoop& loop);
  ~PluginManager();
  PluginManager(const PluginManager&) = delete;
  PluginManager& operator=(const PluginManager&) = delete;

  // Takes the loop's initial controller, then serves requests on its own thread.
  void start();
  void stop();

  // Queues a swap; `done` runs on the manager thread once it switched or was refused.
  void request_swap(const std::string& name_or_path, const std::string& params_yaml, Done done);
  // Blocking: loads and vets every `swap:` of the mission and hands the instances to the loop
  // for their items. Empty on success, else why the mission cannot be flown.
  std::string prepare_mission(const mission::Mission& m);

  // What is loaded, active, warm and installed, and every swap so far.
  nlohmann::json plugins_json();
  // Name of a controller the loop reports (by address).
  std::string name_of(const LoadedPlugin* p);

 private:
  struct Job {
    std::string plugin, params;
    Done done;
  };
  // Checks, vets and loads; nullptr and a reason on refusal.
  std::unique_ptr<LoadedPlugin> vet_and_load(const std::string& name_or_path, const std::string& params_yaml,
                                             std::string& why);
  void run();
  void drain_loop();  // released instances, reports and samples from the RT thread
  SwapOutcome do_swap(const Job& job);

  ManagerConfig cfg_;
  model::VehicleModel vehicle_;
  ControlLoop& loop_;

  std::mutex m_;  // guards everything below
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stop_ = false;
  std::map<const LoadedPlugin*, std::unique_ptr<LoadedPlugin>> owned_;
  std::deque<VetSample> recent_;  // the newest few hundred cycles, for vetting
  std::vector<SwapRecord> history_;
  uint32_t next_id_ = 1;
  std::thread thread_;
};

}  // namespace flight::daemon
