#pragma once
// The catalogue of physics effects flight-fit can name: for each, its parameters with physical
// bounds, where a fit starts, the formula in words, and how its parameters map onto the model file's
// `effects:` section (lib/model effects.hpp holds the formulas themselves).
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "flight/model/vehicle_model.hpp"
#include "replay.hpp"

namespace flight::modelfit {

struct ParamSpec {
  std::string name;  // the key in the model file, e.g. dx_per_s
  double lower, upper;
  double nominal = 0.0;  // its value when the nominal model is right (the effect is absent)
  // Held at its start value, not fitted: a choice (which motor) made by trying each start, or a
  // constant that only sets a unit (a battery's voltage).
  bool fixed = false;
  // What a real vehicle of this size can have (from the model file's mass, arm and rotor count),
  // narrower than the fit's bounds where physics says so: a fit outside it has found something
  // else, and the effect is not named. plausible_why says where the range comes from.
  double plausible_lower = -std::numeric_limits<double>::infinity();
  double plausible_upper = std::numeric_limits<double>::infinity();
  std::string plausible_why = {};
};

struct EffectSpec {
  std::string name;     // the catalogue name, e.g. rotor_drag
  std::string formula;  // in words, with its source
  std::vector<ParamSpec> params;
  // Starting points tried by the fit (several where the cost has more than one valley).
  std::vector<std::vector<double>> starts;
  // Enables the effect in e with parameters p (params.size() values).
  std::function<void(const double* p, model::ModelEffects& e)> apply;
  // Empty when the recording can show the effect, else why not (it is then not a candidate).
  std::function<std::string(const Replay& r)> identifiable;
  // Effects of one group are alternatives: at most one of them is named. thrust_scale and
  // mass_error both change the thrust-to-weight ratio that the forces show; only the torques tell
  // them apart, and with one in the set the other merely trades against it.
  std::string group;
  // A candidate only once one of these is in the set (wind pushes only through a drag effect).
  std::vector<std::string> needs_one_of = {};
  // Effects whose signature resembles this one's on some data (reported; the tests check that the
  // right one of them is named).
  std::vector<std::string> look_alikes = {};
};

std::vector<EffectSpec> catalogue(const model::VehicleModel& nominal);

}  // namespace flight::modelfit
