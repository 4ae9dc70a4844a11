#include "robustness_seed002.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

#include "flight/control/heli2dof_lpf_pid.hpp"
#include "flight/control/lti.hpp"
#include "flight/control/siso_loop.hpp"
#include "flight/plot/svg.hpp"
#include "papers_seed002.hpp"

namespace flight::design {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The decoupler and trim of the nominal Table I linearisation (what a designer has).
struct NominalDesign {
  control::Heli2DofDecoupler d;
  Eigen::Vector2d trim;
};
NominalDesign nominal_design() {
  const model::Heli2DofLinear l = model::linearise_heli2dof(model::Heli2DofModel{});
  return {control::static_decoupler(l.B.bottomRows<2>()), l.trim_v};
}

class HeliLoop {
 public:
  virtual ~HeliLoop() = default;
  virtual Eigen::Vector2d update(double ref_pitch, double ref_yaw, double pitch, double yaw) = 0;
};

class LpfPidLoop final : public HeliLoop {
 public:
  LpfPidLoop(const control::LpfPidGains& p, const control::LpfPidGains& y, const NominalDesign& n, double period)
      : c_(p, y, n.d, n.trim, period) {}
  Eigen::Vector2d update(double rp, double ry, double p, double y) override { return c_.update(rp, ry, p, y); }

 private:
  control::Heli2DofLpfPid c_;
};

// A transfer-function controller per axis on e = r - y (Tustin), decoupled and trimmed as above.
class LtiLoop final : public HeliLoop {
 public:
  LtiLoop(const control::TransferFunction& p, const control::TransferFunction& y, const NominalDesign& n, double period)
      : n_(n) {
    axis_[0] = control::c2d_tustin(control::realise(p), period);
    axis_[1] = control::c2d_tustin(control::realise(y), period);
    for (int i = 0; i < 2; ++i) x_[i] = Eigen::VectorXd::Zero(axis_[i].A.rows());
  }
  Eigen::Vector2d update(double rp, double ry, double p, double y) override {
    const double e[2] = {rp - p, ry - y};
    double v[2];
    for (int i = 0; i < 2; ++i) {
      v[i] = (axis_[i].C * x_[i])(0, 0) + axis_[i].D(0, 0) * e[i];
      x_[i] = axis_[i].A * x_[i] + axis_[i].B * e[i];
    }
    return n_.trim + Eigen::Vector2d(v[0] + n_.d.gp * v[1], n_.d.gy * v[0] + v[1]);
  }

 private:
  NominalDesign n_;
  control::StateSpace axis_[2];
  Eigen::VectorXd x_[2];
};

std::unique_ptr<HeliLoop> make_loop(HeliController c, double period) {
  const NominalDesign n = nominal_design();
  const double inf = kInf;
  switch (c) {
    case HeliController::proposed:  // printed; the amplifier's 24 V as the output limit (conditional integration)
      return std::make_unique<LpfPidLoop>(control::LpfPidGains{1.26e3, 0.000126, 112.0, 209e-6, 0.2e-3, 1.0, inf, 24.0},
                                          control::LpfPidGains{0.00353, 0.000216, 27.3, 463e-7, 1e-4, 1.0, inf, 24.0}, n,
                                          period);
    case HeliController::optimal_pid:  // N as MATLAB's filter coefficient (Table II's reading)
      return std::make_unique<LpfPidLoop>(control::LpfPidGains{492.32, 1688.88, 25.02, 1.0 / 95.87, 0.0, 1.0, inf, 24.0},
                                          control::LpfPidGains{6.9e-5, 1.7727e-7, 0.004699, 1.0 / 0.0716, 0.0, 1.0, inf, 24.0},
                                          n, period);
    case HeliController::hinf:
      return std::make_unique<LtiLoop>(seed002_hinf(true), seed002_hinf(false), n, period);
    case HeliController::ours:
      return std::make_unique<LpfPidLoop>(control::heli2dof_table1_pitch_gains(), control::heli2dof_table1_yaw_gains(), n,
                                          period);
  }
  return nullptr;
}

Spread spread(std::vector<double> v) {
  Spread s;
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  s.defined = static_cast<int>(v.size());
  if (v.empty()) {
    s.min = s.median = s.max = kNaN;
    return s;
  }
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

}  // namespace

const char* heli_controller_name(HeliController c) {
  switch (c) {
    case HeliController::proposed: return "proposed LPF-PID";
    case HeliController::optimal_pid: return "optimal PID";
    case HeliController::hinf: return "standard H-inf";
    case HeliController::ours: return "ours (LPF-PID)";
  }
  return "?";
}

AxisRun fly_heli(HeliController c, bool pitch_axis, const model::Heli2DofModel& m, const RobustnessSettings& s,
                 bool noise, unsigned noise_seed) {
  const std::unique_ptr<HeliLoop> loop = make_loop(c, s.period_s);
  model::Heli2DofPlant plant(m);
  std::mt19937 rng(noise_seed);
  std::normal_distribution<double> gauss(0.0, s.noise_rad);
  const int axis = pitch_axis ? 0 : 1, other = 1 - axis;
  const double step = pitch_axis ? s.pitch_step_rad : s.yaw_step_rad;
  const double T = s.period_s;
  const long n = std::lround(s.t_end_s / T), pulse = std::lround(s.pulse_start_s / T);
  const long pulse_end = std::lround((s.pulse_start_s + s.pulse_length_s) / T), tail = std::lround(1.0 / T);
  const long every = std::max(1L, std::lround(0.01 / T));
  AxisRun r;
  long last_out = -1;
  double tail_sum = 0.0;
  bool finite = true;
  for (long k = 0; k < n; ++k) {
    const Eigen::Vector2d ref = pitch_axis ? Eigen::Vector2d(step, 0.0) : Eigen::Vector2d(0.0, step);
    const Eigen::Vector4d& x = plant.state();
    const double mp = x[0] + (noise ? gauss(rng) : 0.0), my = x[1] + (noise ? gauss(rng) : 0.0);
    const Eigen::Vector2d u = loop->update(ref[0], ref[1], mp, my);
    if (!u.allFinite()) {
      finite = false;
      break;
    }
    r.max_command_v = std::max(r.max_command_v, u.cwiseAbs().maxCoeff());
    Eigen::Vector2d dist = Eigen::Vector2d::Zero();
    if (k >= pulse && k < pulse_end) dist[axis] = s.pulse_nm;
    plant.step(T, u, dist);
    const Eigen::Vector4d& x1 = plant.state();
    if (!x1.allFinite()) {
      finite = false;
      break;
    }
    const double e = ref[axis] - x1[axis];
    r.other_axis_rad = std::max(r.other_axis_rad, std::abs(x1[other]));
    if (k < pulse) {
      r.iae_step += std::abs(e) * T / step;
    } else {
      r.iae_disturbance += std::abs(e) * T;
      r.peak_deviation_rad = std::max(r.peak_deviation_rad, std::abs(e));
      if (std::abs(e) > s.band * step) last_out = k;
    }
    if (k >= n - tail) tail_sum += std::abs(e);
    if (k % every == 0) {
      r.t_s.push_back(static_cast<double>(k + 1) * T);
      r.y.push_back(x1[axis] / step);
    }
  }
  if (!finite) {
    r.iae_step = r.iae_disturbance = r.peak_deviation_rad = kInf;
    r.recovery_s = kNaN;
    r.follows = false;
    return r;
  }
  r.recovery_s = last_out < 0 ? 0.0 : last_out >= n - 1 ? kNaN : static_cast<double>(last_out + 1 - pulse) * T;
  r.follows = tail_sum / static_cast<double>(tail) < 0.05 * step;
  return r;
}

std::vector<model::Heli2DofModel> seed002_varied_plants(const RobustnessSettings& s) {
  std::mt19937 rng(s.seed);
  std::uniform_real_distribution<double> f(1.0 - s.variation, 1.0 + s.variation);
  std::vector<model::Heli2DofModel> plants;
  for (int i = 0; i < s.samples; ++i) {
    model::Heli2DofModel m;
    for (double* p : {&m.kp1_nm_per_v, &m.kp2_nm_per_v, &m.ky1_nm_per_v, &m.ky2_nm_per_v, &m.bp_nms, &m.by_nms, &m.jp_kgm2,
                      &m.jy_kgm2, &m.mass_kg, &m.arm_m})
      *p *= f(rng);
    plants.push_back(m);
  }
  return plants;
}

std::vector<RobustnessRow> robustness_study(const RobustnessSettings& s) {
  const model::Heli2DofModel nominal;
  const auto plants = seed002_varied_plants(s);
  std::vector<RobustnessRow> rows;
  for (const bool pitch : {true, false}) {
    for (const HeliController c : kHeliControllers) {
      RobustnessRow row{c, pitch, {}, {}, {}, 0, {}, {}, {}, {}};
      row.clean = fly_heli(c, pitch, nominal, s, false, 0);
      row.noisy = fly_heli(c, pitch, nominal, s, true, s.seed);
      std::vector<double> iae, dist, rec, peak;
      for (size_t i = 0; i < plants.size(); ++i) {
        AxisRun r = fly_heli(c, pitch, plants[i], s, true, s.seed + 1 + static_cast<unsigned>(i));
        r.t_s.clear();
        r.y.clear();
        row.follows += r.follows ? 1 : 0;
        iae.push_back(r.iae_step);
        dist.push_back(r.iae_disturbance);
        rec.push_back(r.recovery_s);
        peak.push_back(r.peak_deviation_rad);
        row.varied.push_back(std::move(r));
      }
      row.iae_step = spread(iae);
      row.iae_disturbance = spread(dist);
      row.recovery_s = spread(rec);
      row.peak_deviation_rad = spread(peak);
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

std::string robustness_table(const std::vector<RobustnessRow>& rows, const RobustnessSettings& s) {
  std::ostringstream o;
  char b[400];
  std::snprintf(b, sizeof b,
                "seed 002 robustness on the nonlinear Table I helicopter: step (pitch %.2g rad, yaw %.2g rad), pulse "
                "%.2g N m for %.2g s at %.3g s, noise %.2g mrad; +-%.0f %% Monte Carlo over %d plants\n",
                s.pitch_step_rad, s.yaw_step_rad, s.pulse_nm, s.pulse_length_s, s.pulse_start_s, s.noise_rad * 1e3,
                s.variation * 100, s.samples);
  o << b;
  std::snprintf(b, sizeof b, "%-5s %-17s | %-8s %-8s %-9s %-8s %-8s | %-7s %-18s %-22s %-16s\n", "axis", "controller",
                "IAE/step", "+noise", "dist IAE", "recov s", "peak", "follows", "IAE/step min..max",
                "dist IAE med [max]", "recov med [max]");
  o << b;
  auto num = [](double v, const char* fmt = "%.3g") {
    char t[32];
    if (std::isnan(v)) return std::string("never");
    if (std::isinf(v)) return std::string("inf");
    std::snprintf(t, sizeof t, fmt, v);
    return std::string(t);
  };
  for (const auto& r : rows) {
    const std::string rec_max = r.recovery_s.defined < static_cast<int>(r.varied.size()) ? "never" : num(r.recovery_s.max);
    std::snprintf(b, sizeof b, "%-5s %-17s | %-8s %-8s %-9s %-8s %-8s | %3d/%-3zu %-18s %-22s %-16s\n",
                  r.pitch_axis ? "pitch" : "yaw", heli_controller_name(r.controller), num(r.clean.iae_step).c_str(),
                  num(r.noisy.iae_step).c_str(), num(r.noisy.iae_disturbance).c_str(), num(r.noisy.recovery_s).c_str(),
                  num(r.noisy.peak_deviation_rad).c_str(), r.follows, r.varied.size(),
                  (num(r.iae_step.min) + ".." + num(r.iae_step.max)).c_str(),
                  (num(r.iae_disturbance.median) + " [" + num(r.iae_disturbance.max) + "]").c_str(),
                  (num(r.recovery_s.median) + " [" + rec_max + "]").c_str());
    o << b;
  }
  o << "IAE/step: int |r - y| dt / step before the pulse (s); dist IAE: after it (rad s); recov: from the pulse until "
       "back within 2 % of the step for good; peak: largest |r - y| after the pulse (rad); follows: mean |r - y| over "
       "the last second under 5 % of the step; medians over the runs where the figure is defined\n";
  return o.str();
}

std::string write_robustness_plot(const std::string& path, const std::vector<RobustnessRow>& rows,
                                  const RobustnessSettings& s) {
  std::ofstream f(path);
  if (!f) return "cannot write plot '" + path + "'";
  const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"};
  const double W = 1100, H = 860;
  f << plot::svg_begin(W, H)
    << plot::text(20, 24, "seed 002 on the nonlinear Table I helicopter: step, pulse disturbance, measurement noise", 15)
    << plot::text(20, 42,
                  "top: nominal plant with noise (angle / step); bottom: log10 IAE, bar = nominal with noise, "
                  "whisker = min..max over the +-20 % Monte Carlo",
                  11, "start", "#555");
  // Responses, clipped to the plot's range.
  for (int a = 0; a < 2; ++a) {
    const bool pitch = a == 0;
    plot::Box b{70, 70 + a * 230.0, 980, 170, 0.0, s.t_end_s, -0.5, 2.0};
    f << plot::axes(b, a == 1 ? "t (s)" : "", pitch ? "pitch / step" : "yaw / step");
    f << plot::line(b, 0.0, 1.0, s.t_end_s, 1.0, "#999") << plot::line(b, s.pulse_start_s, -0.5, s.pulse_start_s, 2.0, "#bbb");
    int i = 0;
    for (const auto& r : rows) {
      if (r.pitch_axis != pitch) continue;
      std::vector<std::pair<double, double>> pts;
      for (size_t k = 0; k < r.noisy.t_s.size(); ++k) pts.emplace_back(r.noisy.t_s[k], std::clamp(r.noisy.y[k], -0.5, 2.0));
      f << plot::polyline(b, pts, colors[i % 4], false);
      if (pitch) f << plot::text(b.x + b.w - 150, b.y + 16 + 14 * i, heli_controller_name(r.controller), 11, "start", colors[i % 4]);
      ++i;
    }
  }
  // IAE bars: step IAE and disturbance IAE, pitch and yaw.
  const char* titles[4] = {"pitch: IAE / step", "pitch: disturbance IAE", "yaw: IAE / step", "yaw: disturbance IAE"};
  for (int panel = 0; panel < 4; ++panel) {
    const bool pitch = panel < 2, step_iae = panel % 2 == 0;
    plot::Box b{70 + panel * 260.0, 560, 200, 220, -0.5, 3.5, -4.0, 2.0};
    f << plot::axes(b, titles[panel], panel == 0 ? "log10 IAE" : "");
    int i = 0;
    for (const auto& r : rows) {
      if (r.pitch_axis != pitch) continue;
      auto lg = [](double v) { return std::clamp(std::log10(std::max(v, 1e-6)), -4.0, 2.0); };
      const double v = step_iae ? r.noisy.iae_step : r.noisy.iae_disturbance;
      const Spread& sp = step_iae ? r.iae_step : r.iae_disturbance;
      f << plot::bar(b, i - 0.35, i + 0.35, -4.0, lg(v), colors[i % 4]);
      if (sp.defined > 0) f << plot::line(b, i, lg(sp.min), i, lg(sp.max), "#000", 1.5);
      ++i;
    }
  }
  f << plot::svg_end();
  return f ? std::string() : "error writing plot '" + path + "'";
}

}  // namespace flight::design
