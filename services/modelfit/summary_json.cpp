#include "summary_json.hpp"

#include <cmath>

namespace flight::modelfit {

namespace {
// JSON has no NaN: a standard error that could not be computed is null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json numbers(const std::map<std::string, double>& m) {
  nlohmann::json o = nlohmann::json::object();
  for (const auto& [k, v] : m) o[k] = number(v);
  return o;
}
nlohmann::json vector3(const Eigen::Vector3d& v) { return nlohmann::json::array({number(v.x()), number(v.y()), number(v.z())}); }

nlohmann::json bias(const ImuBias& b) {
  return {{"value", vector3(b.value)}, {"stderr", vector3(b.stderr_)}, {"over_s", number(b.span_s)},
          {"from", "mean difference to the state's own differences in the air (body axes)"}};
}
}  // namespace

nlohmann::json to_json(const Diagnosis& d) {
  nlohmann::json j;
  j["mismatch"] = nlohmann::json::array();
  for (const auto& m : d.mismatch) {
    nlohmann::json seg = nlohmann::json::array();
    for (const auto& [a, b] : m.segments) seg.push_back({a, b});
    j["mismatch"].push_back({{"channel", m.channel}, {"segments", seg}, {"regime", m.regime},
                             {"regime_auc", m.regime_auc}, {"regime_variable", m.regime_variable},
                             {"fraction", m.fraction}});
  }
  j["effects"] = nlohmann::json::array();
  for (const auto& e : d.effects)
    j["effects"].push_back({{"name", e.name}, {"params", numbers(e.params)}, {"stderr", numbers(e.stderr_)},
                            {"formula", e.formula}});
  j["heldout"] = {{"rmse_before", numbers(d.rmse_before)},
                  {"rmse_after", numbers(d.rmse_after)},
                  {"improvement", number(d.improvement)},
                  {"improvement_whole_flight", number(d.improvement_whole)},
                  {"rmse_kind", "held-out residual averaged over the detection window (its systematic part)"},
                  {"blocks", d.folds},
                  {"blocks_are", d.folds_are_flights ? "flights: each predicted by the fit on the others" : "time blocks of the flight"}};
  if (d.folds_are_flights) {
    j["heldout"]["improvement_by_flight"] = nlohmann::json::array();
    for (const double v : d.improvement_by_flight) j["heldout"]["improvement_by_flight"].push_back(number(v));
  }
  j["verdict"] = d.missing_physics ? "missing_physics" : "no_missing_physics";
  j["noise_floor"] = numbers(d.noise_floor);
  j["channels"] = {{"force", d.sources.force}, {"torque", d.sources.torque}};
  if (d.sources.force == "accelerometer") {
    j["channels"]["accel_bias_mps2"] = bias(d.sources.accel_bias);
    j["channels"]["accel_noise_mps2"] = vector3(d.accel_noise_mps2);
  }
  if (d.sources.torque == "gyro") {
    j["channels"]["gyro_bias_radps"] = bias(d.sources.gyro_bias);
    j["channels"]["gyro_noise_radps"] = vector3(d.gyro_noise_radps);
  }
  j["candidates"] = nlohmann::json::array();
  for (const auto& c : d.candidates)
    j["candidates"].push_back({{"round", c.round}, {"name", c.name}, {"bic_gain", number(c.bic_gain)},
                               {"cv_gain", number(c.cv_gain)}, {"blocks_improved", c.blocks_improved}, {"blocks_worse", c.blocks_worse},
                               {"window_gain", number(c.window_gain)}, {"max_z", number(c.max_z)},
                               {"accepted", c.accepted}, {"rule", c.rule}, {"margin", number(c.margin)}, {"note", c.note}, {"params", numbers(c.params)}});
  return j;
}

nlohmann::json coverage_json(const SourceReport& r) {
  nlohmann::json j = {{"join", r.join}, {"state", r.state}, {"airborne_s", r.airborne_s}, {"used_s", r.used_s}, {"fraction", r.fraction()}};
  if (!r.unusable.empty()) j["longest_unused"] = r.unusable;
  return j;
}

nlohmann::json to_json(const FopdtFit& f) {
  return {{"model", "K exp(-L s) / (tau s + 1)"},
          {"ok", f.ok},
          {"message", f.message},
          {"params", {{"K", number(f.gain)}, {"tau_s", number(f.tau_s)}, {"L_s", number(f.delay_s)}, {"offset", number(f.offset)}}},
          {"stderr", {{"K", number(f.gain_se)}, {"tau_s", number(f.tau_se)}, {"L_s", number(f.delay_se)}}},
          {"rmse", number(f.rmse)},
          {"fit_percent", number(f.fit_percent)}};
}

}  // namespace flight::modelfit
