#pragma once
// Loads a controller plugin through the C ABI (plugins/include/flight/plugin_api.h) and owns it:
// the dlopen handle, the entry table and one instance. Every refusal says why. [non-rt]
#include <memory>
#include <string>

#include "flight/model/vehicle_model.hpp"
#include "flight/plugin_api.h"

namespace flight::daemon {

struct PluginPolicy {
  std::string allowed_dir;           // empty: any directory (tests, development)
  bool require_root_owned = false;   // else: owned by root or by the daemon's own user
};

class LoadedPlugin {
 public:
  ~LoadedPlugin();
  LoadedPlugin(const LoadedPlugin&) = delete;
  LoadedPlugin& operator=(const LoadedPlugin&) = delete;

  [[nodiscard]] const flight_plugin_entry_t& entry() const { return *entry_; }
  [[nodiscard]] flight_plugin_instance* instance() const { return instance_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::string name() const { return entry_->name ? entry_->name : "?"; }

  // [rt]
  int32_t step(const flight_plugin_input& in, flight_plugin_output& out) const {
    return entry_->step(instance_, &in, &out);
  }

 private:
  friend std::unique_ptr<LoadedPlugin> load_plugin(const std::string&, const PluginPolicy&, const flight_vehicle&,
                                                   const std::string&, double, std::string&);
  LoadedPlugin() = default;
  void* handle_ = nullptr;
  const flight_plugin_entry_t* entry_ = nullptr;
  flight_plugin_instance* instance_ = nullptr;
  std::string path_;
};

// name_or_path: "pid_cascade" (looked up as <allowed_dir>/pid_cascade.so) or a path to a .so.
std::string resolve_plugin_path(const std::string& name_or_path, const std::string& plugin_dir);

// Where the file is, who owns it, who may write it, whether it is ELF: empty when acceptable.
std::string check_plugin_file(const std::string& path, const PluginPolicy& policy);

// Checks the file, loads it, checks the ABI, creates an instance. nullptr + err on any failure.
std::unique_ptr<LoadedPlugin> load_plugin(const std::string& path, const PluginPolicy& policy,
                                          const flight_vehicle& vehicle, const std::string& params_yaml,
                                          double period_s, std::string& err);

flight_vehicle to_abi(const model::VehicleModel& m);
// Empty when a plugin of this output kind can fly the vehicle, else why not: a 2-DOF helicopter
// takes motor voltages only, a multirotor anything but. load_plugin refuses a mismatch before
// create().
std::string output_kind_mismatch(int32_t output_kind, const flight_vehicle& v);

}  // namespace flight::daemon
