// flight-design: the design routines on the command line. `papers` prints the seeds' numbers
// next to ours with the interpretation each needed (a table, or --json FILE).
// Seeds 000 (papers_seed000.hpp), 001 and 004 (papers_seed001_004.hpp) and 002 (papers_seed002.hpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "papers_seed000.hpp"
#include "papers_seed001_004.hpp"
#include "papers_seed002.hpp"
#include "robustness_seed002.hpp"

namespace {

nlohmann::json values(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  auto one = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  if (v.size() == 1) return one(v[0]);
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(one(x));
  return a;
}

std::string text(const std::vector<double>& v) {
  if (v.empty()) return "-";
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) {
    char b[32];
    std::snprintf(b, sizeof b, std::isfinite(v[i]) ? "%.4g" : "n/a", v[i]);
    s += (i ? " " : "") + std::string(b);
  }
  return s;
}

// The model file seed 001's numbers come from: the source tree beside a build tree, else the
// installed configuration.
std::string default_model() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (const auto& c : {self / "../../deploy/models/quadrotor.yaml", fs::path("/etc/flight/models/quadrotor.yaml")})
    if (fs::exists(c)) return fs::weakly_canonical(c).string();
  return "deploy/models/quadrotor.yaml";
}

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json run_json(const flight::design::AxisRun& r) {
  return {{"iae_step_per_unit", number(r.iae_step)},     {"iae_disturbance_rad_s", number(r.iae_disturbance)},
          {"recovery_s", number(r.recovery_s)},          {"peak_deviation_rad", number(r.peak_deviation_rad)},
          {"other_axis_max_rad", number(r.other_axis_rad)}, {"follows", r.follows},
          {"max_command_v", number(r.max_command_v)}};
}

nlohmann::json spread_json(const flight::design::Spread& s) {
  return {{"min", number(s.min)}, {"median", number(s.median)}, {"max", number(s.max)}, {"defined", s.defined}};
}

int robustness(const flight::design::RobustnessSettings& s, const std::string& json_path, const std::string& plot_path) {
  const auto rows = flight::design::robustness_study(s);
  std::fputs(flight::design::robustness_table(rows, s).c_str(), stdout);
  if (!plot_path.empty()) {
    const std::string err = flight::design::write_robustness_plot(plot_path, rows, s);
    if (!err.empty()) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
  }
  if (!json_path.empty()) {
    nlohmann::json j;
    j["settings"] = {{"period_s", s.period_s}, {"pitch_step_rad", s.pitch_step_rad}, {"yaw_step_rad", s.yaw_step_rad},
                     {"pulse_start_s", s.pulse_start_s}, {"pulse_length_s", s.pulse_length_s}, {"pulse_nm", s.pulse_nm},
                     {"t_end_s", s.t_end_s}, {"noise_rad", s.noise_rad}, {"variation", s.variation},
                     {"samples", s.samples}, {"seed", s.seed}};
    for (const auto& r : rows) {
      auto& e = j[r.pitch_axis ? "pitch" : "yaw"][flight::design::heli_controller_name(r.controller)];
      e["nominal"] = run_json(r.clean);
      e["nominal_noise"] = run_json(r.noisy);
      e["varied"] = {{"follows", r.follows}, {"runs", r.varied.size()}, {"iae_step_per_unit", spread_json(r.iae_step)},
                     {"iae_disturbance_rad_s", spread_json(r.iae_disturbance)},
                     {"recovery_s", spread_json(r.recovery_s)}, {"peak_deviation_rad", spread_json(r.peak_deviation_rad)}};
    }
    std::ofstream f(json_path);
    if (!(f << j.dump(2) << "\n")) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-design: control design routines and the papers' numbers"};
  app.require_subcommand(1);
  auto* papers = app.add_subcommand("papers", "the seeds' printed numbers next to ours");
  std::string json_path, model = default_model();
  papers->add_option("--json", json_path, "also write them as JSON: {seed: {key: {paper, ours, note}}}");
  papers->add_option("--model", model, "vehicle model file for seeds 001 and 004 (seed 001's Table I)")->check(CLI::ExistingFile);
  auto* robust = app.add_subcommand("robustness", "seed 002's robustness study on the nonlinear helicopter");
  flight::design::RobustnessSettings rs;
  std::string robust_json, robust_plot;
  robust->add_option("--json", robust_json, "also write the results as JSON");
  robust->add_option("--plot", robust_plot, "write an SVG plot (responses and IAE)");
  robust->add_option("--samples", rs.samples, "Monte Carlo plants (+-20 % on every Table I parameter)")->check(CLI::Range(1, 10000));
  robust->add_option("--seed", rs.seed, "seed of the plants and the noise");
  robust->add_option("--noise", rs.noise_rad, "measurement noise, standard deviation (rad)")->check(CLI::Range(0.0, 0.1));
  CLI11_PARSE(app, argc, argv);
  if (robust->parsed()) return robustness(rs, robust_json, robust_plot);

  const std::vector<std::pair<std::string, std::vector<flight::design::PaperRow>>> seeds = {
      {"seed000", flight::design::seed000_rows()},
      {"seed001", flight::design::seed001_rows(model)},
      {"seed002", flight::design::seed002_rows()},
      {"seed004", flight::design::seed004_rows(model)}};
  nlohmann::json j;
  for (const auto& [seed, rows] : seeds) {
    if (rows.empty()) {
      std::fprintf(stderr, "flight-design: no %s numbers (cannot read %s?)\n", seed.c_str(), model.c_str());
      return 1;
    }
    std::printf("%-40s %-14s %-30s\n", seed.c_str(), "paper", "ours");
    for (const auto& r : rows) {
      j[seed][r.key] = {{"paper", values(r.paper)}, {"ours", values(r.ours)}, {"note", r.note}};
      std::printf("%-40s %-14s %-30s\n", r.key.c_str(), text(r.paper).c_str(), text(r.ours).c_str());
    }
    std::printf("\nnotes:\n");
    std::string last;
    for (const auto& r : rows)
      if (r.note != last) std::printf("  %s: %s\n", r.key.c_str(), (last = r.note).c_str());
    std::printf("\n");
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!(f << j.dump(2) << "\n")) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
