#include "diagnose.hpp"

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace flight::modelfit {

namespace fm = flight::model;

namespace {

// Nominal value of a parameter: what the effect has when the nominal model is right.
double nominal_value(const EffectSpec& e, size_t i, const fm::VehicleModel&) { return e.params[i].nominal; }

// The cross-validation's blocks: each flight of several (fit on the others, score on it), else
// `folds` contiguous time blocks of the one.
struct Folds {
  int count = 0;
  std::vector<int> of;  // block of each interval
};

Folds make_folds(const Replay& r, int folds) {
  Folds f;
  f.of.resize(r.n);
  if (r.log->flights() >= 2) {
    f.count = static_cast<int>(r.log->flights());
    for (size_t k = 0; k < r.n; ++k) f.of[k] = static_cast<int>(r.log->flight_of(k));
  } else {
    f.count = folds;
    for (size_t k = 0; k < r.n; ++k) f.of[k] = std::min(folds - 1, static_cast<int>(k * static_cast<size_t>(folds) / r.n));
  }
  return f;
}

std::vector<uint8_t> block_mask(const Folds& folds, int fold, bool inside) {
  std::vector<uint8_t> m(folds.of.size());
  for (size_t k = 0; k < m.size(); ++k) m[k] = (folds.of[k] == fold) == inside;
  return m;
}

struct CrossValidation {
  std::vector<double> chi2_block;   // held-out chi-square per block
  std::vector<double> residual;     // out-of-fold residual, channel * n + k
  std::vector<double> params_mean;
};

CrossValidation cross_validate(const Replay& r, const std::vector<const EffectSpec*>& set, const Weights& w,
                               const std::vector<double>& start, const Folds& folds) {
  CrossValidation cv;
  cv.residual.assign(static_cast<size_t>(r.channels) * r.n, 0.0);
  std::vector<double> res;
  for (int f = 0; f < folds.count; ++f) {
    const auto train = block_mask(folds, f, false), test = block_mask(folds, f, true);
    fm::ModelEffects e;
    if (!set.empty()) {
      FitOptions fo;
      fo.covariance = false;
      fo.max_iterations = 15;  // it starts at the whole recording's optimum, a few steps away
      size_t at = 0;
      for (const auto* s : set) {
        fo.start.emplace_back(start.begin() + static_cast<std::ptrdiff_t>(at),
                              start.begin() + static_cast<std::ptrdiff_t>(at + s->params.size()));
        at += s->params.size();
      }
      const auto fit = fit_effects(r, set, w, train, fo);
      e = fit.ok ? fit.effects : effects_of(set, start);
    }
    cv.chi2_block.push_back(chi2(r, e, w, test));
    residual(r, e, res);
    for (int c = 0; c < r.channels; ++c)
      for (size_t k = 0; k < r.n; ++k)
        if (test[k]) cv.residual[static_cast<size_t>(c) * r.n + k] = res[static_cast<size_t>(c) * r.n + k];
  }
  return cv;
}

// Per channel RMS of the windowed residual, and the total in noise-floor units.
double windowed_ms(const Replay& r, const std::vector<double>& res, const Weights& w, size_t win,
                   std::vector<double>* per_channel, std::vector<double>* smoothed) {
  double total = 0.0;
  if (per_channel) per_channel->assign(static_cast<size_t>(r.channels), 0.0);
  if (smoothed) smoothed->assign(res.size(), 0.0);
  size_t valid = 0;
  for (size_t k = 0; k < r.n; ++k) valid += r.valid[k];
  for (int c = 0; c < r.channels; ++c) {
    const auto cc = static_cast<size_t>(c);
    const std::vector<double> x(res.begin() + static_cast<std::ptrdiff_t>(cc * r.n),
                                res.begin() + static_cast<std::ptrdiff_t>((cc + 1) * r.n));
    const auto s = window_mean(x, r.valid, win);
    double ms = 0.0;
    for (size_t k = 0; k < r.n; ++k)
      if (r.valid[k]) ms += s[k] * s[k];
    ms /= static_cast<double>(std::max<size_t>(1, valid));
    if (per_channel) (*per_channel)[cc] = std::sqrt(ms);
    if (smoothed) std::copy(s.begin(), s.end(), smoothed->begin() + static_cast<std::ptrdiff_t>(cc * r.n));
    total += ms / (w.sigma[cc] * w.sigma[cc]);
  }
  return total;
}

// Why the parameters of the effects `add` (from `at` in p) are not what a vehicle of this size
// can have, or "" when they are.
std::string implausible(const std::vector<const EffectSpec*>& add, const std::vector<double>& p, size_t at) {
  for (const auto* e : add)
    for (const auto& ps : e->params) {
      const double v = p[at++];
      if (ps.fixed || (v >= ps.plausible_lower && v <= ps.plausible_upper)) continue;
      char b[300];
      std::snprintf(b, sizeof b, "%s.%s = %.4g is outside what this vehicle can have [%.3g, %.3g] (%s)", e->name.c_str(),
                    ps.name.c_str(), v, ps.plausible_lower, ps.plausible_upper, ps.plausible_why.c_str());
      return b;
    }
  return {};
}

// The largest, over channels, 99th percentile of a change's windowed magnitude, in units of that
// window's noise (the floor over sqrt(window): white noise averaged). The percentile, not the
// RMS, so that a brief effect (a take-off, a gust) is judged where it acts; `where` gets the channel.
double change_over_noise(const Replay& r, const std::vector<double>& change, const Weights& w, size_t win, std::string* where) {
  double best = 0.0;
  for (int c = 0; c < r.channels; ++c) {
    const auto cc = static_cast<size_t>(c);
    const std::vector<double> x(change.begin() + static_cast<std::ptrdiff_t>(cc * r.n),
                                change.begin() + static_cast<std::ptrdiff_t>((cc + 1) * r.n));
    const auto s = window_mean(x, r.valid, win);
    std::vector<double> mag;
    for (size_t k = 0; k < r.n; ++k)
      if (r.valid[k]) mag.push_back(std::abs(s[k]));
    if (mag.empty() || !(w.sigma[cc] > 0)) continue;
    const auto q = mag.begin() + static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(mag.size() - 1));
    std::nth_element(mag.begin(), q, mag.end());
    const double m = *q / (w.sigma[cc] / std::sqrt(static_cast<double>(win)));
    if (m > best) {
      best = m;
      if (where) *where = r.names[cc];
    }
  }
  return best;
}

// The first channel and held-out block in which the candidate's windowed residual has a larger
// RMS than without it by more than the channel's noise floor; "" when there is none. The sum
// over blocks and channels can improve while one channel of one flight gets much worse (a thrust
// gain that fits the others and ruins the vertical force of the one held out).
std::string channel_worse(const Replay& r, const Folds& folds, const std::vector<double>& smooth_new,
                          const std::vector<double>& smooth_cur, const Weights& w) {
  for (int b = 0; b < folds.count; ++b)
    for (int c = 0; c < r.channels; ++c) {
      const auto cc = static_cast<size_t>(c);
      double ms_new = 0.0, ms_cur = 0.0;
      size_t n = 0;
      for (size_t k = 0; k < r.n; ++k) {
        if (!r.valid[k] || folds.of[k] != b) continue;
        ms_new += smooth_new[cc * r.n + k] * smooth_new[cc * r.n + k];
        ms_cur += smooth_cur[cc * r.n + k] * smooth_cur[cc * r.n + k];
        ++n;
      }
      if (n == 0) continue;
      const double rms_new = std::sqrt(ms_new / static_cast<double>(n)), rms_cur = std::sqrt(ms_cur / static_cast<double>(n));
      if (rms_new - rms_cur > w.sigma[cc]) {
        char s[300];
        std::snprintf(s, sizeof s, "makes %s worse on held-out %s %d: windowed RMS %.3g -> %.3g, more than its noise floor %.3g",
                      r.names[cc].c_str(), r.log->flights() >= 2 ? "flight" : "block", b + 1, rms_cur, rms_new, w.sigma[cc]);
        return s;
      }
    }
  return {};
}

}  // namespace

void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
}

std::string diagnose(const FlightLog& log, const fm::VehicleModel& nominal, const DiagnoseOptions& opts,
                     Diagnosis& out) {
  out = Diagnosis{};
  Replay r;
  if (auto e = make_replay(log, nominal, r); !e.empty()) return e;
  auto progress = [&](const std::string& what, double f) {
    if (opts.progress) opts.progress(what, f);
  };
  out.channels = r.names;
  std::vector<double> res0;
  residual(r, fm::ModelEffects{}, res0);
  const Weights w = noise_floor(r, res0);
  for (int c = 0; c < r.channels; ++c) out.noise_floor[r.names[static_cast<size_t>(c)]] = w.sigma[static_cast<size_t>(c)];
  out.sources = r.sources;
  // Back from the floor to the sensor: the force is m times the mean of two readings, the torque
  // J times the difference of two over the sample period.
  for (int a = 0; a < 3; ++a) {
    if (r.sources.force == "accelerometer")
      out.accel_noise_mps2[a] = w.sigma[static_cast<size_t>(a)] * std::sqrt(2.0) / nominal.mass_kg;
    if (r.sources.torque == "gyro")
      out.gyro_noise_radps[a] = w.sigma[static_cast<size_t>(kForceChannels + a)] * r.mean_dt / (std::sqrt(2.0) * nominal.inertia_kgm2[a]);
  }
  const size_t win = std::max<size_t>(1, static_cast<size_t>(std::lround(opts.window_s / r.mean_dt)));
  out.mismatch = locate(r, res0, w, opts.window_s, opts.threshold);

  const auto cat = catalogue(nominal);
  std::vector<uint8_t> all(r.n, 1);
  size_t n_res = 0;
  double chi_cur = chi2(r, fm::ModelEffects{}, w, all, &n_res);
  const double penalty_per_param = std::log(static_cast<double>(n_res));
  std::vector<const EffectSpec*> current;
  std::vector<double> cur_params;
  FitResult cur_fit;
  const Folds folds = make_folds(r, opts.folds);
  out.folds = folds.count;
  out.folds_are_flights = r.log->flights() >= 2;
  CrossValidation cv_cur = cross_validate(r, {}, w, {}, folds);
  for (const auto& e : cat)
    if (auto why = e.identifiable(r); !why.empty()) {
      Candidate c;
      c.name = e.name;
      c.note = "not a candidate: " + why;
      c.rule = "not_identifiable";
      out.candidates.push_back(c);
    }

  auto in_set = [&](const std::vector<const EffectSpec*>& set, const std::string& name) {
    return std::any_of(set.begin(), set.end(), [&](const EffectSpec* s) { return s->name == name; });
  };
  // Whether e may join `set`: not in it, identifiable, no effect of its group already there.
  auto may_join = [&](const EffectSpec& e, const std::vector<const EffectSpec*>& set) {
    if (in_set(set, e.name) || !e.identifiable(r).empty()) return false;
    return e.group.empty() ||
           std::none_of(set.begin(), set.end(), [&](const EffectSpec* s) { return s->group == e.group; });
  };
  // A candidate adds one effect to the set, or two at once: an effect that needs another (wind
  // acts through drag) together with it, tried only in a round where no single effect was
  // accepted. Alone, drag may not explain a windy flight well enough to be accepted, and wind
  // cannot be tried without it.
  struct Tried {
    std::vector<const EffectSpec*> add;
    FitResult fit;
    double bic_gain;
    [[nodiscard]] size_t params() const {
      size_t n = 0;
      for (const auto* e : add) n += e->params.size();
      return n;
    }
    [[nodiscard]] std::string name() const {
      std::string n;
      for (const auto* e : add) n += (n.empty() ? "" : "+") + e->name;
      return n;
    }
  };

  for (int round = 1; round <= opts.max_effects; ++round) {
    // Fits `add` after the current set on the whole recording: the effects already found start
    // where they were, each new one at each of its starts.
    auto fit_candidate = [&](const std::vector<const EffectSpec*>& add) -> std::optional<Tried> {
      auto set = current;
      set.insert(set.end(), add.begin(), add.end());
      std::vector<std::vector<std::vector<double>>> combos{{}};
      for (const auto* e : add) {
        std::vector<std::vector<std::vector<double>>> next;
        for (const auto& c : combos)
          for (const auto& st : e->starts) {
            auto n = c;
            n.push_back(st);
            next.push_back(std::move(n));
          }
        combos = std::move(next);
      }
      FitResult best;
      for (const auto& starts : combos) {
        FitOptions one;
        size_t at = 0;
        for (const auto* s : current) {
          one.start.emplace_back(cur_params.begin() + static_cast<std::ptrdiff_t>(at),
                                 cur_params.begin() + static_cast<std::ptrdiff_t>(at + s->params.size()));
          at += s->params.size();
        }
        one.start.insert(one.start.end(), starts.begin(), starts.end());
        auto f = fit_effects(r, set, w, all, one);
        if (f.ok && (!best.ok || f.chi2 < best.chi2)) best = f;
      }
      if (!best.ok) return std::nullopt;
      Tried t{add, best, 0.0};
      t.bic_gain = chi_cur - best.chi2 - penalty_per_param * static_cast<double>(t.params());
      return t;
    };

    std::vector<Tried> tried;
    std::vector<std::pair<const EffectSpec*, const EffectSpec*>> pairs;  // (needed, needing), for the second pass
    const size_t total = cat.size();
    for (size_t i = 0; i < total; ++i) {
      const auto& e = cat[i];
      progress("round " + std::to_string(round) + ": fitting " + e.name,
               (static_cast<double>(round - 1) + static_cast<double>(i) / static_cast<double>(total)) / opts.max_effects);
      if (!may_join(e, current)) continue;
      if (!e.needs_one_of.empty() &&
          std::none_of(e.needs_one_of.begin(), e.needs_one_of.end(), [&](const std::string& n) { return in_set(current, n); })) {
        Candidate c;
        c.round = round;
        c.name = e.name;
        c.note = "not a candidate alone yet: needs one of";
        for (const auto& n : e.needs_one_of) c.note += " " + n;
        c.note += " in the set";
        c.rule = "needs_another";
        out.candidates.push_back(c);
        for (const auto& n : e.needs_one_of)
          for (const auto& other : cat)
            if (other.name == n && may_join(other, current)) pairs.emplace_back(&other, &e);
        continue;
      }
      if (auto t = fit_candidate({&e})) tried.push_back(std::move(*t));
    }

    // Cross-validates the tried candidates in BIC order until one is accepted; true if one was.
    auto validate = [&](std::vector<Tried>& list) {
      std::sort(list.begin(), list.end(), [](const Tried& a, const Tried& b) { return a.bic_gain > b.bic_gain; });
      bool accepted_any = false;
      int validated = 0;
      // Every candidate of this round was fitted after the set as it stood when the round began
      // (the set grows below once one is accepted, and must not shift where the others' parameters sit).
      size_t at = 0;
      for (const auto* s : current) at += s->params.size();
      for (const auto& t : list) {
        Candidate c;
        c.round = round;
        c.name = t.name();
        c.bic_gain = t.bic_gain;
        // For a pair, the effect that needs the other must stand out on its own parameters too:
        // otherwise it rides on the other's evidence.
        double z_last = 0.0;
        size_t q = at;
        for (size_t a = 0; a < t.add.size(); ++a)
          for (size_t p = 0; p < t.add[a]->params.size(); ++p, ++q) {
            c.params[t.add[a]->params[p].name] = t.fit.params[q];
            const double se = t.fit.stderr_[q];
            // A parameter whose error could not be estimated is no evidence either way.
            if (!(se > 1e-12 * (1.0 + std::abs(t.fit.params[q]))) || !std::isfinite(se)) continue;
            const double z = std::abs(t.fit.params[q] - nominal_value(*t.add[a], p, nominal)) / se;
            if (!std::isfinite(z)) continue;
            c.max_z = std::max(c.max_z, z);
            if (a + 1 == t.add.size()) z_last = std::max(z_last, z);
          }
        // Candidates are cross-validated in BIC order until one is accepted (at most max_validated per round,
        // which bounds the cost); the rest are recorded with their BIC evidence.
        if (accepted_any || validated >= opts.max_validated) {
          c.note = accepted_any ? "lower BIC gain than the effect accepted in this round"
                                : "not cross-validated (" + std::to_string(opts.max_validated) + " were)";
          c.rule = accepted_any ? "lower_bic_than_accepted" : "not_validated";
          out.candidates.push_back(c);
          continue;
        }
        auto set = current;
        set.insert(set.end(), t.add.begin(), t.add.end());
        // A fit that ends on a physical bound (other than the nominal value, as zero drag is) has not
        // found that effect: it is absorbing something else, typically an effect it trades off with.
        std::string at_bound;
        {
          size_t k = 0;
          for (const auto* e : set)
            for (size_t p = 0; p < e->params.size(); ++p, ++k) {
              const auto& ps = e->params[p];
              if (ps.fixed) continue;
              const double v = t.fit.params[k], span = ps.upper - ps.lower, nom = nominal_value(*e, p, nominal);
              const bool low = v - ps.lower < 1e-6 * span && std::abs(ps.lower - nom) > 1e-9 * span;
              const bool high = ps.upper - v < 1e-6 * span && std::abs(ps.upper - nom) > 1e-9 * span;
              if (low || high) at_bound = e->name + "." + ps.name;
            }
        }
        if (t.bic_gain <= 0.0) {
          c.note = "BIC does not improve";
          c.rule = "bic";
          out.candidates.push_back(c);
          continue;
        }
        if (!at_bound.empty()) {
          c.note = "the fit ends on the physical bound of " + at_bound;
          c.rule = "bound";
          out.candidates.push_back(c);
          continue;
        }
        if (auto why = implausible(t.add, t.fit.params, at); !why.empty()) {
          c.note = why;
          c.rule = "implausible";
          out.candidates.push_back(c);
          continue;
        }
        // What the candidate changes, with the others as this fit left them: too small to matter
        // is not a discovery, however many samples make it significant.
        {
          const std::vector<double> without(t.fit.params.begin(), t.fit.params.begin() + static_cast<std::ptrdiff_t>(at));
          std::vector<double> res_with, res_without;
          residual(r, effects_of(set, t.fit.params), res_with);
          residual(r, effects_of(current, without), res_without);
          for (size_t i = 0; i < res_with.size(); ++i) res_with[i] -= res_without[i];
          std::string where;
          c.margin = change_over_noise(r, res_with, w, win, &where);
          if (c.margin < opts.noise_margin) {
            char b[200];
            std::snprintf(b, sizeof b, "what it changes (largest on %s) is %.2f times the windowed noise, under the margin %.1f",
                          where.c_str(), c.margin, opts.noise_margin);
            c.note = b;
            c.rule = "noise_margin";
            out.candidates.push_back(c);
            continue;
          }
        }
        ++validated;
        progress("round " + std::to_string(round) + ": cross-validating " + c.name, static_cast<double>(round) / opts.max_effects);
        const auto cv = cross_validate(r, set, w, t.fit.params, folds);
        const double need = penalty_per_param * static_cast<double>(t.params());
        for (size_t b = 0; b < cv.chi2_block.size(); ++b) {
          const double g = cv_cur.chi2_block[b] - cv.chi2_block[b];
          c.cv_gain += g;
          if (g > 0) ++c.blocks_improved;
          if (g < -need) ++c.blocks_worse;
        }
        std::vector<double> per_new, per_cur, smooth_new, smooth_cur;
        windowed_ms(r, cv.residual, w, win, &per_new, &smooth_new);
        windowed_ms(r, cv_cur.residual, w, win, &per_cur, &smooth_cur);
        const std::string worse = channel_worse(r, folds, smooth_new, smooth_cur, w);
        // The channel the candidate helps most: an effect that shows on one axis (drag on x and y)
        // must not be judged by the channels it leaves alone.
        c.window_gain = -1.0;
        for (size_t ch = 0; ch < per_new.size(); ++ch)
          if (per_cur[ch] > 0) c.window_gain = std::max(c.window_gain, 1.0 - (per_new[ch] * per_new[ch]) / (per_cur[ch] * per_cur[ch]));
        if (c.cv_gain <= need) c.note = "held-out chi-square does not improve by more than the BIC penalty", c.rule = "held_out_chi2";
        else if (c.blocks_worse > 1) c.note = "makes more than one held-out block worse", c.rule = "blocks_worse";
        else if (!worse.empty()) c.note = worse, c.rule = "channel_worse";
        else if (c.window_gain < opts.min_window_gain)
          c.note = "the held-out systematic residual hardly changes", c.rule = "systematic_residual";
        else if (c.max_z < 3.0) c.note = "no parameter differs from nominal by 3 standard errors", c.rule = "significance";
        else if (t.add.size() > 1 && z_last < 3.0)
          c.note = "no parameter of " + t.add.back()->name + " differs from nominal by 3 standard errors", c.rule = "significance";
        else c.accepted = true;
        out.candidates.push_back(c);
        if (!c.accepted) continue;
        accepted_any = true;
        current = set;
        cur_params = t.fit.params;
        cur_fit = t.fit;
        chi_cur = t.fit.chi2;
        cv_cur = cv;
      }
      return accepted_any;
    };

    bool accepted = validate(tried);
    if (!accepted && !pairs.empty()) {
      std::vector<Tried> second;
      for (const auto& [needed, needing] : pairs) {
        progress("round " + std::to_string(round) + ": fitting " + needed->name + "+" + needing->name,
                 static_cast<double>(round) / opts.max_effects);
        if (auto t = fit_candidate({needed, needing})) second.push_back(std::move(*t));
      }
      accepted = validate(second);
    }
    if (!accepted) break;
  }

  // Held-out RMSE per channel, before (nominal) and after (out-of-fold fits of the chosen set).
  const auto cv0 = cross_validate(r, {}, w, {}, folds);
  std::vector<double> rb, ra;
  const double ms_before = windowed_ms(r, cv0.residual, w, win, &rb, &out.before);
  const double ms_after = windowed_ms(r, cv_cur.residual, w, win, &ra, &out.after);
  for (int c = 0; c < r.channels; ++c) {
    out.rmse_before[r.names[static_cast<size_t>(c)]] = rb[static_cast<size_t>(c)];
    out.rmse_after[r.names[static_cast<size_t>(c)]] = ra[static_cast<size_t>(c)];
  }
  out.improvement_whole = ms_before > 0 ? 1.0 - std::sqrt(ms_after / ms_before) : 0.0;
  // Where there is an effect: over the mismatch segments of the channels that have them, in
  // noise-floor units (a take-off effect is a few per cent of the flight and would otherwise be
  // averaged away by the rest of it).
  double seg_before = 0.0, seg_after = 0.0;
  for (const auto& m : out.mismatch) {
    const auto c = static_cast<size_t>(std::find(r.names.begin(), r.names.end(), m.channel) - r.names.begin());
    for (size_t k = 0; k < r.n; ++k) {
      if (!r.valid[k]) continue;
      const bool inside = std::any_of(m.segments.begin(), m.segments.end(),
                                      [&](const auto& s) { return r.t_mid[k] >= s.first && r.t_mid[k] <= s.second; });
      if (!inside) continue;
      const double b = out.before[c * r.n + k] / w.sigma[c], a = out.after[c * r.n + k] / w.sigma[c];
      seg_before += b * b;
      seg_after += a * a;
    }
  }
  out.improvement = seg_before > 0 ? 1.0 - std::sqrt(seg_after / seg_before) : out.improvement_whole;
  if (out.folds_are_flights) {
    // Each flight as predicted by the fit on the others: the test of a finding on data it never saw.
    std::vector<double> fb(log.flights(), 0.0), fa(log.flights(), 0.0);
    for (int c = 0; c < r.channels; ++c) {
      const auto cc = static_cast<size_t>(c);
      for (size_t k = 0; k < r.n; ++k) {
        if (!r.valid[k]) continue;
        const double b = out.before[cc * r.n + k] / w.sigma[cc], a = out.after[cc * r.n + k] / w.sigma[cc];
        fb[log.flight_of(k)] += b * b;
        fa[log.flight_of(k)] += a * a;
      }
    }
    for (size_t f = 0; f < fb.size(); ++f) out.improvement_by_flight.push_back(fb[f] > 0 ? 1.0 - std::sqrt(fa[f] / fb[f]) : 0.0);
  }
  out.t = r.t_mid;
  out.valid = r.valid;
  out.measured = r.measured_all;
  out.predicted_after.resize(out.measured.size());
  for (size_t i = 0; i < out.measured.size(); ++i) out.predicted_after[i] = out.measured[i] - cv_cur.residual[i];
  for (auto& g : regime_series(r)) out.regimes[g.key] = std::move(g.value);
  out.missing_physics = !current.empty();
  out.fitted = cur_fit.effects;
  size_t at = 0;
  for (const auto* s : current) {
    NamedEffect ne;
    ne.name = s->name;
    ne.formula = s->formula;
    for (const auto& p : s->params) {
      ne.params[p.name] = cur_fit.params[at];
      ne.stderr_[p.name] = cur_fit.stderr_[at];
      ++at;
    }
    out.effects.push_back(ne);
  }
  progress("done", 1.0);
  return {};
}

}  // namespace flight::modelfit
