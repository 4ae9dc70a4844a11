// flight-design: the design routines on the command line. `papers` prints the seeds' numbers
// next to ours with the interpretation each needed (a table, or --json FILE).
// Seeds 001 and 004 (papers_seed001_004.hpp) and 002 (papers_seed002.hpp); seed 000's numbers
// are still only in its papers test.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "papers_seed001_004.hpp"
#include "papers_seed002.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-design: control design routines and the papers' numbers"};
  app.require_subcommand(1);
  auto* papers = app.add_subcommand("papers", "the seeds' printed numbers next to ours");
  std::string json_path, model = default_model();
  papers->add_option("--json", json_path, "also write them as JSON: {seed: {key: {paper, ours, note}}}");
  papers->add_option("--model", model, "vehicle model file for seed 001's numbers (its Table I)")->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  const std::vector<std::pair<std::string, std::vector<flight::design::PaperRow>>> seeds = {
      {"seed001", flight::design::seed001_rows(model)},
      {"seed002", flight::design::seed002_rows()},
      {"seed004", flight::design::seed004_rows()}};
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
