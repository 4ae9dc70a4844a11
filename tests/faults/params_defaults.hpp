#pragma once
// The params a plugin's params.yaml documents as its defaults (`default: none` left out), written
// out as one params file: what the checker and the plugin's create() must both accept.
#include <yaml-cpp/yaml.h>

#include <string>

namespace flight::faults {

inline YAML::Node params_defaults(const YAML::Node& group, int& leaves) {
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : group) {
    const YAML::Node s = kv.second;
    if (!s.IsMap()) continue;
    if (!s["description"]) {
      out[kv.first.Scalar()] = params_defaults(s, leaves);
      continue;
    }
    const YAML::Node d = s["default"];
    if (!d || (d.IsScalar() && d.Scalar() == "none")) continue;
    out[kv.first.Scalar()] = d;
    ++leaves;
  }
  return out;
}

inline std::string params_defaults_yaml(const std::string& params_yaml_path, int& leaves) {
  YAML::Emitter e;
  e << params_defaults(YAML::LoadFile(params_yaml_path), leaves);
  return e.c_str();
}

}  // namespace flight::faults
