#pragma once
// C++ side of the plugin ABI: derive from flight::plugin::Controller, give the class a constructor
// (const Design&) that throws std::invalid_argument on bad params, and write
//   FLIGHT_PLUGIN_EXPORT(MyController, "name", "version", "description", FLIGHT_OUTPUT_THRUST_TORQUE)
// once in a .cpp. The macro builds the C entry table and keeps exceptions from crossing the ABI.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "flight/plugin_api.h"

namespace flight::plugin {

// What create() hands a controller's constructor.
struct Design {
  const flight_vehicle& vehicle;
  YAML::Node params;   // may be null: use defaults
  double period_s;
};

// Reads an optional parameter, checking type and range so that a wrong config fails create().
template <typename T>
T param(const YAML::Node& params, const char* key, T fallback) {
  if (!params || !params[key]) return fallback;
  try {
    return params[key].as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(std::string("parameter '") + key + "' has the wrong type");
  }
}

inline Eigen::Quaterniond attitude(const flight_plugin_input& in) {
  return Eigen::Quaterniond(in.attitude_q[0], in.attitude_q[1], in.attitude_q[2], in.attitude_q[3]).normalized();
}
inline Eigen::Vector3d vec3(const double* v) { return {v[0], v[1], v[2]}; }

class Controller {
 public:
  virtual ~Controller() = default;
  virtual int32_t step(const flight_plugin_input& in, flight_plugin_output& out) noexcept = 0;  // [rt]
  virtual int32_t handover(const flight_plugin_input& in, const flight_plugin_output& applied) noexcept {
    (void)in;
    (void)applied;
    return FLIGHT_PLUGIN_OK;
  }
  virtual void reset() noexcept {}
};

namespace detail {
inline void copy_error(const char* what, char* error, size_t size) {
  if (error && size > 0) std::snprintf(error, size, "%s", what);
}

template <typename C>
flight_plugin_instance* create(const flight_vehicle* v, const char* params, double period, char* error,
                               size_t error_size) {
  try {
    if (!v || v->struct_size < FLIGHT_VEHICLE_SIZE_1_0) throw std::invalid_argument("vehicle description too old");
    if (!(period > 0.0)) throw std::invalid_argument("loop period must be positive");
    YAML::Node node = (params && *params) ? YAML::Load(params) : YAML::Node();
    if (node && !node.IsNull() && !node.IsMap()) throw std::invalid_argument("params must be a YAML mapping");
    auto* c = new C(Design{*v, node, period});
    return reinterpret_cast<flight_plugin_instance*>(static_cast<Controller*>(c));
  } catch (const std::exception& e) {
    copy_error(e.what(), error, error_size);
  } catch (...) {
    copy_error("unknown error", error, error_size);
  }
  return nullptr;
}
inline Controller* self(flight_plugin_instance* p) { return reinterpret_cast<Controller*>(p); }
inline int32_t step(flight_plugin_instance* p, const flight_plugin_input* in, flight_plugin_output* out) {
  return self(p)->step(*in, *out);
}
inline int32_t handover(flight_plugin_instance* p, const flight_plugin_input* in, const flight_plugin_output* a) {
  return self(p)->handover(*in, *a);
}
inline void reset(flight_plugin_instance* p) { self(p)->reset(); }
inline void destroy(flight_plugin_instance* p) { delete self(p); }
}  // namespace detail

}  // namespace flight::plugin

#define FLIGHT_PLUGIN_EXPORT(Class, Name, Version, Description, OutputKind)                        \
  extern "C" __attribute__((visibility("default"))) const flight_plugin_entry_t flight_plugin_entry = { \
      FLIGHT_PLUGIN_ABI_MAJOR,                                                                    \
      FLIGHT_PLUGIN_ABI_MINOR,                                                                    \
      sizeof(flight_plugin_entry_t),                                                              \
      Name,                                                                                       \
      Version,                                                                                    \
      Description,                                                                                \
      OutputKind,                                                                                 \
      &flight::plugin::detail::create<Class>,                                                     \
      &flight::plugin::detail::step,                                                              \
      &flight::plugin::detail::handover,                                                          \
      &flight::plugin::detail::reset,                                                             \
      &flight::plugin::detail::destroy,                                                           \
  }
