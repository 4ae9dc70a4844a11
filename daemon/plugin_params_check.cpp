#include "plugin_params_check.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

namespace flight::daemon {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool is_leaf(const YAML::Node& s) { return s.IsMap() && s["description"]; }

std::string join(const std::string& prefix, const std::string& key) { return prefix.empty() ? key : prefix + "." + key; }

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// What was given, for a message. Only short scalars are quoted: the text may be a file that was
// never meant to be params (a key file, /etc/shadow), and the message ends up in the journal.
std::string shown(const YAML::Node& v) {
  if (!v || v.IsNull()) return "nothing";
  if (v.IsSequence()) return "a list";
  if (v.IsMap()) return "a mapping";
  const std::string& s = v.Scalar();
  return s.size() <= 40 ? "'" + s + "'" : "a text";
}

bool is_name(const YAML::Node& key) {
  if (!key.IsScalar() || key.Scalar().empty() || key.Scalar().size() > 64) return false;
  return std::all_of(key.Scalar().begin(), key.Scalar().end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
}

bool number(const YAML::Node& v, double& out) {
  if (!v.IsScalar()) return false;
  try {
    out = v.as<double>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

std::string unit_of(const YAML::Node& leaf) {
  const YAML::Node u = leaf["unit"];
  return u && u.IsScalar() ? u.Scalar() : "";
}

// Optimal string alignment distance: a swap of neighbours, as in "posiiton", costs one edit.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

void all_paths(const YAML::Node& group, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& kv : group) {
    const std::string path = join(prefix, kv.first.Scalar());
    out.push_back(path);
    if (!is_leaf(kv.second) && kv.second.IsMap()) all_paths(kv.second, path, out);
  }
}

// A sibling one or two edits away; failing that, the same name elsewhere in the schema (a gain
// written at the top level instead of inside its group); failing that, what the group takes.
std::string unknown_key(const YAML::Node& root, const YAML::Node& group, const std::string& prefix, const std::string& key) {
  std::string best;
  size_t best_d = 3;
  std::string names;
  for (const auto& kv : group) {
    const std::string& k = kv.first.Scalar();
    names += (names.empty() ? "" : ", ") + k;
    const size_t d = edit_distance(key, k);
    if (d < best_d && 2 * d < std::max(key.size(), k.size())) {
      best = join(prefix, k);
      best_d = d;
    }
  }
  const std::string msg = "unknown key " + join(prefix, key);
  if (!best.empty()) return msg + " (did you mean " + best + "?)";
  std::vector<std::string> paths, same;
  all_paths(root, "", paths);
  for (const auto& p : paths)
    if (p == key || (p.size() > key.size() && p.compare(p.size() - key.size() - 1, std::string::npos, "." + key) == 0))
      same.push_back(p);
  if (!same.empty()) {
    std::string list;
    for (const auto& p : same) list += (list.empty() ? "" : ", ") + p;
    return msg + " (did you mean " + (same.size() > 1 ? "one of " : "") + list + "?)";
  }
  return msg + " (" + (prefix.empty() ? "the plugin" : prefix) + " takes " + names + ")";
}

std::string check_number(const std::string& path, const YAML::Node& leaf, const YAML::Node& v) {
  const std::string unit = unit_of(leaf);
  double x = 0.0;
  if (!number(v, x))
    return path + " has the wrong type: wants a number" + (unit.empty() ? "" : " in " + unit) + ", got " + shown(v);
  const double lo = leaf["min"] ? leaf["min"].as<double>() : -kInf;
  const double hi = leaf["max"] ? leaf["max"].as<double>() : kInf;
  if (!(x >= lo && x <= hi))  // NaN too
    return path + " = " + num(x) + " is outside [" + num(lo) + ", " + num(hi) + "]" + (unit.empty() ? "" : " " + unit);
  return {};
}

// Booleans compare as the plugin reads them (yaml-cpp's as<bool>: true, yes, on...), names as text.
std::string check_choice(const std::string& path, const YAML::Node& values, const YAML::Node& v) {
  std::string list;
  for (const auto& a : values) {
    list += (list.empty() ? "" : ", ") + a.Scalar();
    if (!v.IsScalar()) continue;
    bool ab = false, vb = false;
    const bool boolean = YAML::convert<bool>::decode(a, ab);
    if (boolean ? YAML::convert<bool>::decode(v, vb) && ab == vb : a.Scalar() == v.Scalar()) return {};
  }
  return path + " has the wrong value " + shown(v) + ": wants one of " + list;
}

std::string check_leaf(const std::string& path, const YAML::Node& leaf, const YAML::Node& v) {
  if (const YAML::Node values = leaf["values"]) return check_choice(path, values, v);
  const YAML::Node def = leaf["default"];
  if (!def || !def.IsSequence()) return check_number(path, leaf, v);
  // A list of numbers, or of [re, im] pairs (state_feedback_observer's poles).
  if (!v.IsSequence()) return path + " has the wrong type: wants a list, got " + shown(v);
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    const YAML::Node e = v[i];
    if (e.IsSequence() && e.size() == 2) {
      for (size_t k = 0; k < 2; ++k)
        if (auto why = check_number(at + "[" + std::to_string(k) + "]", leaf, e[k]); !why.empty()) return why;
    } else if (auto why = check_number(at, leaf, e); !why.empty()) {
      return why;
    }
  }
  return {};
}

std::string check_group(const YAML::Node& root, const YAML::Node& group, const std::string& prefix, const YAML::Node& given) {
  std::set<std::string> seen;
  for (const auto& kv : given) {
    // Not echoed: a line of /etc/shadow parses as a key, hash and all.
    if (!is_name(kv.first))
      return "a key in " + (prefix.empty() ? "the params" : prefix) +
             " is not a parameter name (letters, digits, _ and -): is this a params file?";
    const std::string& key = kv.first.Scalar();
    const std::string path = join(prefix, key);
    // yaml-cpp keeps both entries of a repeated key and the plugin reads the first: say so
    // rather than let the one the user looked at last be ignored.
    if (!seen.insert(key).second) return path + " is given twice";
    const YAML::Node s = group[key];
    if (!s) return unknown_key(root, group, prefix, key);
    std::string why;
    if (is_leaf(s)) {
      why = check_leaf(path, s, kv.second);
    } else if (kv.second.IsMap()) {
      why = check_group(root, s, path, kv.second);
    } else if (!kv.second.IsNull()) {  // `position:` with nothing keeps the defaults, as `{}` does
      std::string names;
      for (const auto& c : s) names += (names.empty() ? "" : ", ") + c.first.Scalar();
      why = path + " is a group (" + names + "): wants a mapping, got " + shown(kv.second);
    }
    if (!why.empty()) return why;
  }
  return {};
}

}  // namespace

std::string check_plugin_params(const std::string& schema_yaml, const std::string& params_yaml) {
  YAML::Node schema;
  try {
    schema = YAML::Load(schema_yaml);
  } catch (const YAML::Exception& e) {
    return "the plugin's params schema is not valid YAML: " + e.msg;
  }
  if (!schema.IsMap()) return "the plugin's params schema is not a mapping";
  YAML::Node params;
  try {
    params = YAML::Load(params_yaml);
  } catch (const YAML::Exception& e) {
    return "params are not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ", column " +
           std::to_string(e.mark.column + 1) + ")";
  }
  if (!params || params.IsNull()) return {};
  if (!params.IsMap())
    return "params must be a mapping of parameter names to values (see the plugin's params.yaml), got " +
           std::string(params.IsSequence() ? "a list" : "a text");
  try {
    return check_group(schema, schema, "", params);
  } catch (const YAML::Exception& e) {
    // Only the schema's own numbers (min, max) are converted unguarded.
    return "the plugin's params schema is malformed: " + e.msg;
  }
}

bool plugin_params_empty(const std::string& params_yaml) {
  try {
    const YAML::Node n = YAML::Load(params_yaml);
    return !n || n.IsNull() || (n.IsMap() && n.size() == 0);
  } catch (const YAML::Exception&) {
    return false;
  }
}

}  // namespace flight::daemon
