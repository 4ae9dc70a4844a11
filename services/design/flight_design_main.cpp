// flight-design: the design routines on the command line. `papers` prints the seeds' numbers
// next to ours with the interpretation each needed (a table, or --json FILE).
// So far: seed 002 (papers_seed002.hpp); the other seeds' numbers are in the papers tests.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flight-design: control design routines and the papers' numbers"};
  app.require_subcommand(1);
  auto* papers = app.add_subcommand("papers", "the seeds' printed numbers next to ours");
  std::string json_path;
  papers->add_option("--json", json_path, "also write them as JSON: {seed: {key: {paper, ours, note}}}");
  CLI11_PARSE(app, argc, argv);

  const auto rows = flight::design::seed002_rows();
  nlohmann::json j;
  std::printf("%-40s %-14s %-30s\n", "seed002", "paper", "ours");
  for (const auto& r : rows) {
    j["seed002"][r.key] = {{"paper", values(r.paper)}, {"ours", values(r.ours)}, {"note", r.note}};
    std::printf("%-40s %-14s %-30s\n", r.key.c_str(), text(r.paper).c_str(), text(r.ours).c_str());
  }
  std::printf("\nnotes:\n");
  std::string last;
  for (const auto& r : rows)
    if (r.note != last) std::printf("  %s: %s\n", r.key.c_str(), (last = r.note).c_str());
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!(f << j.dump(2) << "\n")) {
      std::fprintf(stderr, "cannot write %s\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
