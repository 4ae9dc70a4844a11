#pragma once
// Checks a controller plugin's params against the schema the plugin ships (its params.yaml,
// embedded in the .so and exported as flight_plugin_params_schema, plugin_api.h), before create()
// sees them: a misspelt key or a gain out of its documented range is refused with the key named,
// instead of being ignored or flown. [non-rt]
//
// The schema is PX4's params layout: a leaf is a map with a `description` and either
//   {unit, min, max, default}   a number (min/max may be .inf; missing means unbounded;
//                               a list default, e.g. poles, means a list of numbers or of
//                               [re, im] pairs), or
//   {values: [...], default}    one of the values (booleans or names);
// any other map is a group, walked recursively. `default: none` means there is no default.
#include <string>

namespace flight::daemon {

// Empty when params_yaml (possibly empty: every default) is acceptable, else one line that names
// the key by its dotted path, e.g. "unknown key position.kpp (did you mean position.kp?)".
std::string check_plugin_params(const std::string& schema_yaml, const std::string& params_yaml);

// Whether the params set nothing (no text, only comments, `{}`): what a plugin without a schema
// may be given.
bool plugin_params_empty(const std::string& params_yaml);

}  // namespace flight::daemon
