#include "plugin_loader.hpp"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>

#include "plugin_params_check.hpp"

namespace flight::daemon {

// The file checks of DESIGN.md's hot-swap section, done before dlopen() runs any of its code.
std::string check_plugin_file(const std::string& path, const PluginPolicy& policy) {
  struct stat st {};
  if (lstat(path.c_str(), &st) != 0) return "plugin '" + path + "' does not exist";
  if (S_ISLNK(st.st_mode)) {
    if (stat(path.c_str(), &st) != 0) return "plugin '" + path + "' is a dangling link";
  }
  if (!S_ISREG(st.st_mode)) return "plugin '" + path + "' is not a regular file";
  if (st.st_mode & (S_IWGRP | S_IWOTH)) return "plugin '" + path + "' is group- or world-writable: refused";
  if (policy.require_root_owned ? st.st_uid != 0 : (st.st_uid != 0 && st.st_uid != geteuid()))
    return "plugin '" + path + "' is owned by uid " + std::to_string(st.st_uid) +
           (policy.require_root_owned ? ", not root: refused" : ", neither root nor this user: refused");
  if (!policy.allowed_dir.empty()) {
    char real_file[PATH_MAX], real_dir[PATH_MAX];
    if (!realpath(path.c_str(), real_file) || !realpath(policy.allowed_dir.c_str(), real_dir))
      return "cannot resolve plugin path or plugin directory '" + policy.allowed_dir + "'";
    const std::string dir = std::string(real_dir) + "/";
    if (std::string(real_file).rfind(dir, 0) != 0)
      return "plugin '" + path + "' is outside the plugin directory " + policy.allowed_dir + ": refused";
  }
  // Only ELF shared objects: a text file or a script renamed .so is refused with a clear message
  // rather than dlopen's.
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "cannot open plugin '" + path + "'";
  unsigned char magic[4] = {};
  const size_t n = std::fread(magic, 1, 4, f);
  std::fclose(f);
  if (n != 4 || magic[0] != 0x7f || magic[1] != 'E' || magic[2] != 'L' || magic[3] != 'F')
    return "plugin '" + path + "' is not a shared library (no ELF header)";
  return {};
}

flight_vehicle to_abi(const model::VehicleModel& m) {
  flight_vehicle v{};
  v.struct_size = sizeof(v);
  v.rotor_count = static_cast<uint32_t>(m.rotor_count);
  v.mass_kg = m.mass_kg;
  v.gravity_mps2 = m.gravity_mps2;
  v.arm_length_m = m.arm_length_m;
  for (int i = 0; i < 3; ++i) v.inertia_kgm2[i] = m.inertia_kgm2[i];
  v.k_thrust = m.k_thrust;
  v.k_drag = m.k_drag;
  v.motor_time_constant_s = m.motor_time_constant_s;
  v.rotor_speed_min_radps = m.rotor_speed_min_radps;
  v.rotor_speed_max_radps = m.rotor_speed_max_radps;
  v.layout = m.layout == model::RotorLayout::plus ? 0 : 1;
  v.vehicle_kind = m.kind == model::VehicleKind::heli2dof ? FLIGHT_VEHICLE_HELI2DOF : FLIGHT_VEHICLE_MULTIROTOR;
  if (m.kind == model::VehicleKind::heli2dof) {
    const model::Heli2DofModel& h = m.heli;
    v.heli_kp1_nm_per_v = h.kp1_nm_per_v;
    v.heli_kp2_nm_per_v = h.kp2_nm_per_v;
    v.heli_ky1_nm_per_v = h.ky1_nm_per_v;
    v.heli_ky2_nm_per_v = h.ky2_nm_per_v;
    v.heli_bp_nms = h.bp_nms;
    v.heli_by_nms = h.by_nms;
    v.heli_jp_kgm2 = h.jp_kgm2;
    v.heli_jy_kgm2 = h.jy_kgm2;
    v.heli_arm_m = h.arm_m;
    for (int i = 0; i < 2; ++i) {
      v.heli_voltage_max_v[i] = h.voltage_max_v[i];
      v.heli_pitch_limits_rad[i] = h.pitch_limits_rad[i];
    }
  }
  return v;
}

std::string output_kind_mismatch(int32_t output_kind, const flight_vehicle& v) {
  const bool heli = FLIGHT_VEHICLE_HAS(&v, vehicle_kind) && v.vehicle_kind == FLIGHT_VEHICLE_HELI2DOF;
  if (heli && output_kind != FLIGHT_OUTPUT_MOTOR_VOLTAGE)
    return "outputs rotor commands (a multirotor controller), but the vehicle model is a 2-DOF helicopter "
           "(kind heli2dof), which takes motor voltages: use a motor-voltage plugin such as heli2dof_lpf_pid";
  if (!heli && output_kind == FLIGHT_OUTPUT_MOTOR_VOLTAGE)
    return "outputs motor voltages (a 2-DOF helicopter controller), but the vehicle model is a multirotor, "
           "which takes rotor commands";
  return {};
}

std::string resolve_plugin_path(const std::string& name_or_path, const std::string& plugin_dir) {
  const bool has_suffix = name_or_path.size() > 3 && name_or_path.compare(name_or_path.size() - 3, 3, ".so") == 0;
  if (name_or_path.find('/') != std::string::npos || has_suffix)
    return name_or_path;
  return (std::filesystem::path(plugin_dir) / (name_or_path + ".so")).string();
}

namespace {

// Against the schema the library exports (plugin_api.h). Without one, only empty params pass:
// a plugin built before schemas existed still flies its defaults, but nothing it is given goes
// unchecked, since unchecked params are how a misspelt key or a gain of 1e6 reached a flight.
std::string check_params(void* handle, const std::string& params_yaml) {
  const auto schema = reinterpret_cast<flight_plugin_params_schema_fn>(dlsym(handle, FLIGHT_PLUGIN_PARAMS_SCHEMA_SYMBOL));
  const char* text = schema ? schema() : nullptr;
  if (text) return check_plugin_params(text, params_yaml);
  if (plugin_params_empty(params_yaml)) return {};
  return "the plugin exports no " FLIGHT_PLUGIN_PARAMS_SCHEMA_SYMBOL ", so they cannot be checked; run it "
         "without params, or rebuild it with its params.yaml (flight_add_plugin embeds it)";
}

}  // namespace

LoadedPlugin::~LoadedPlugin() {
  if (instance_ && entry_ && entry_->destroy) entry_->destroy(instance_);
  if (handle_) dlclose(handle_);
}

std::unique_ptr<LoadedPlugin> load_plugin(const std::string& path, const PluginPolicy& policy,
                                          const flight_vehicle& vehicle, const std::string& params_yaml,
                                          double period_s, std::string& err) {
  if (err = check_plugin_file(path, policy); !err.empty()) return nullptr;
  std::unique_ptr<LoadedPlugin> p(new LoadedPlugin());
  p->path_ = path;
  // RTLD_NOW: an unresolved symbol fails here, not in the middle of a flight.
  p->handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!p->handle_) {
    err = "cannot load plugin '" + path + "': " + dlerror();
    return nullptr;
  }
  p->entry_ = static_cast<const flight_plugin_entry_t*>(dlsym(p->handle_, FLIGHT_PLUGIN_ENTRY_SYMBOL));
  if (!p->entry_) {
    err = "plugin '" + path + "' has no " FLIGHT_PLUGIN_ENTRY_SYMBOL " symbol: not a flightd plugin";
    return nullptr;
  }
  const auto& e = *p->entry_;
  if (e.abi_major != FLIGHT_PLUGIN_ABI_MAJOR) {
    err = "plugin '" + path + "' speaks ABI " + std::to_string(e.abi_major) + "." + std::to_string(e.abi_minor) +
          ", flightd speaks " + std::to_string(FLIGHT_PLUGIN_ABI_MAJOR) + "." + std::to_string(FLIGHT_PLUGIN_ABI_MINOR);
    p->entry_ = nullptr;
    return nullptr;
  }
  if (e.struct_size < sizeof(flight_plugin_entry_t) || !e.create || !e.step || !e.handover || !e.reset || !e.destroy) {
    err = "plugin '" + path + "' has an incomplete entry table";
    p->entry_ = nullptr;
    return nullptr;
  }
  if (e.output_kind < FLIGHT_OUTPUT_ROTOR_SPEED || e.output_kind > FLIGHT_OUTPUT_MOTOR_VOLTAGE) {
    err = "plugin '" + path + "' declares an unknown output kind " + std::to_string(e.output_kind);
    p->entry_ = nullptr;
    return nullptr;
  }
  if (auto why = output_kind_mismatch(e.output_kind, vehicle); !why.empty()) {
    err = "plugin '" + path + "' (" + (e.name ? e.name : "?") + ") " + why;
    p->entry_ = nullptr;
    return nullptr;
  }
  if (auto why = check_params(p->handle_, params_yaml); !why.empty()) {
    err = "plugin '" + p->name() + "': params refused: " + why;
    return nullptr;
  }
  char msg[512] = {};
  p->instance_ = e.create(&vehicle, params_yaml.c_str(), period_s, msg, sizeof(msg));
  if (!p->instance_) {
    msg[sizeof(msg) - 1] = '\0';
    err = "plugin '" + p->name() + "' refused to start: " + (msg[0] ? msg : "no reason given");
    return nullptr;
  }
  return p;
}

}  // namespace flight::daemon
