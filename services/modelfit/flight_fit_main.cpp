// flight-fit: where does a recording differ from the nominal model, which physics was left out,
// and how much better does the model fit with it (on data the fit did not see).
//
//   flight-fit RECORDING.mcap --model MODEL.yaml [--json FILE] [--write-model FILE] [--report DIR]
//   flight-fit tf INPUT.csv OUTPUT.csv [--json FILE]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "csv_source.hpp"
#include "diagnose.hpp"
#include "flight/model/vehicle_model.hpp"
#include "mcap_source.hpp"
#include "report.hpp"
#include "source_report.hpp"
#include "summary_json.hpp"
#include "summary_text.hpp"
#include "tf_fit.hpp"

namespace mf = flight::modelfit;

namespace {

// A signal from a CSV file: the first column is time (s); the value is the column named after the
// colon (file.csv:name), else the second column.
std::string read_signal(const std::string& spec, std::vector<double>& t, std::vector<double>& v) {
  std::string path = spec, col;
  if (const auto at = spec.rfind(':'); at != std::string::npos && at > 1) path = spec.substr(0, at), col = spec.substr(at + 1);
  std::ifstream f(path);
  if (!f) return "cannot open " + path;
  std::string line;
  size_t pick = 1;
  bool first = true;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() < 2) continue;
    char* end = nullptr;
    const double t0 = std::strtod(cells[0].c_str(), &end);
    if (first && end == cells[0].c_str()) {  // a header
      first = false;
      if (!col.empty()) {
        pick = 0;
        for (size_t i = 1; i < cells.size(); ++i)
          if (cells[i] == col) pick = i;
        if (pick == 0) return path + ": no column '" + col + "'";
      }
      continue;
    }
    first = false;
    if (pick >= cells.size()) continue;
    t.push_back(t0);
    v.push_back(std::strtod(cells[pick].c_str(), nullptr));
  }
  return t.size() >= 20 ? "" : path + ": fewer than 20 samples";
}

int write_json(const nlohmann::json& j, const std::string& path) {
  if (path.empty()) return 0;
  std::ofstream f(path);
  f << j.dump(2) << '\n';
  if (!f) {
    std::fprintf(stderr, "flight-fit: cannot write %s\n", path.c_str());
    return 3;
  }
  return 0;
}

void progress_bar(const std::string& what, double fraction) {
  if (!isatty(fileno(stderr))) return;
  const int width = 30, done = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r[%-*s] %3d%% %-50.50s", width, std::string(static_cast<size_t>(std::max(0, done)), '#').c_str(),
               static_cast<int>(fraction * 100), what.c_str());
  if (fraction >= 1.0) std::fprintf(stderr, "\n");
}

}  // namespace

int main(int argc, char** argv) {
  mf::keep_freed_memory();
  CLI::App app{"flight-fit: locate the model mismatch in a recording, name the missing physics, fit it"};
  std::vector<std::string> recordings;
  std::string model_path, json_path, write_model, report_dir, columns;
  mf::McapSourceOptions src;
  mf::DiagnoseOptions opts;
  bool no_speeds = false;
  std::string imu = "auto";
  app.add_option("recordings", recordings,
                 "MCAP recording(s) (flight-recorder), or CSVs with --columns; with several, the effects are fitted on "
                 "all and each flight is predicted by a fit on the others");
  app.add_option("--columns", columns, "column map (YAML) of a CSV recording, e.g. deploy/models/columns/nanobench.yaml");
  app.add_option("--model", model_path, "nominal vehicle model file");
  app.add_option("--json", json_path, "write the JSON summary to this file (- : stdout)");
  app.add_option("--write-model", write_model, "write the model file with the fitted effects enabled");
  app.add_option("--report", report_dir, "write an HTML report and its numbers into this directory");
  bool truth = false;
  app.add_flag("--truth", truth,
               "take the state from flight/plant_truth (the simulator's own checks); by default it comes from "
               "flight/state_estimate whenever the recording has one, as on a real vehicle");
  app.add_flag("--estimate", src.use_estimate, "insist on flight/state_estimate (the default when it is recorded)");
  app.add_option("--vehicle", src.vehicle, "the vehicle namespace to read from a recording of several (a formation: v0, v1, ...)");
  app.add_flag("--no-speeds", no_speeds, "ignore recorded rotor speeds (drive the model from the commands)");
  app.add_option("--imu", imu,
                 "force and rate channels from the recorded IMU: auto (with the estimate or a CSV's columns, not with the "
                 "simulator's truth), on, off (the state's differences)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  app.add_option("--folds", opts.folds, "time blocks of the cross-validation of one recording (several: one block per flight)")
      ->check(CLI::Range(2, 20));
  app.add_option("--window", opts.window_s, "averaging window of the systematic residual, s");
  app.add_option("--max-effects", opts.max_effects, "largest set of effects to name");

  auto* tf = app.add_subcommand("tf", "fit K exp(-L s) / (tau s + 1) from INPUT to OUTPUT (CSV: time, value)");
  std::string tf_in, tf_out, tf_json;
  tf->add_option("input", tf_in, "input signal, file.csv[:column]")->required();
  tf->add_option("output", tf_out, "output signal, file.csv[:column]")->required();
  tf->add_option("--json", tf_json, "write the fit here too");
  CLI11_PARSE(app, argc, argv);

  if (*tf) {
    std::vector<double> tu, u, ty, y;
    if (auto e = read_signal(tf_in, tu, u); !e.empty()) return std::fprintf(stderr, "flight-fit: %s\n", e.c_str()), 2;
    if (auto e = read_signal(tf_out, ty, y); !e.empty()) return std::fprintf(stderr, "flight-fit: %s\n", e.c_str()), 2;
    if (tu != ty) return std::fprintf(stderr, "flight-fit: input and output must share their time column\n"), 2;
    const auto fit = mf::fit_fopdt(tu, u, y);
    const auto j = mf::to_json(fit);
    std::cout << j.dump(2) << '\n';
    if (!fit.ok) return 4;
    return write_json(j, tf_json);
  }
  if (recordings.empty() || model_path.empty()) {
    std::fprintf(stderr, "flight-fit: need RECORDING and --model (or the tf subcommand)\n%s", app.help().c_str());
    return 2;
  }
  flight::model::VehicleModel nominal;
  if (auto e = flight::model::load_vehicle_model(model_path, nominal); !e.empty())
    return std::fprintf(stderr, "flight-fit: %s\n", e.c_str()), 2;
  if (nominal.effects.any())
    std::fprintf(stderr, "flight-fit: note: %s already has effects enabled; the diagnosis starts from the nominal part\n",
                 model_path.c_str());
  src.use_speeds = !no_speeds;
  src.estimate_when_recorded = !truth;
  if (truth && src.use_estimate) return std::fprintf(stderr, "flight-fit: --truth and --estimate exclude each other\n"), 2;
  src.imu = imu == "on" ? mf::McapSourceOptions::Imu::on : imu == "off" ? mf::McapSourceOptions::Imu::off
                                                                          : mf::McapSourceOptions::Imu::automatic;
  std::vector<mf::FlightLog> flights(recordings.size());
  std::vector<mf::SourceReport> sources(recordings.size());
  for (size_t i = 0; i < recordings.size(); ++i) {
    const std::string loaded = columns.empty() ? mf::load_mcap(recordings[i], src, flights[i], sources[i])
                                               : mf::load_csv(recordings[i], columns, flights[i], sources[i]);
    if (!loaded.empty()) return std::fprintf(stderr, "flight-fit: %s\n", loaded.c_str()), 2;
    if (no_speeds) flights[i].speed.clear();
    if (imu == "off") flights[i].accel.clear(), flights[i].gyro.clear();
    if (auto e = mf::usable_error(flights[i], nominal.rotor_count); !e.empty())
      return std::fprintf(stderr, "flight-fit: %s: %s\n", recordings[i].c_str(), e.c_str()), 2;
    for (const auto& w : sources[i].warnings) std::fprintf(stderr, "flight-fit: warning: %s: %s\n", recordings[i].c_str(), w.c_str());
  }
  bool some_speeds = false, all_speeds = true;
  for (const auto& f : flights) {
    some_speeds = some_speeds || f.has_speed();
    all_speeds = all_speeds && f.has_speed();
  }
  if (some_speeds && !all_speeds)
    std::fprintf(stderr, "flight-fit: note: not every recording has rotor speeds; they are left out of all\n");
  const mf::FlightLog log = mf::join(flights);
  opts.progress = progress_bar;
  mf::Diagnosis d;
  if (auto e = mf::diagnose(log, nominal, opts, d); !e.empty()) return std::fprintf(stderr, "flight-fit: %s\n", e.c_str()), 4;
  auto j = mf::to_json(d);
  // Where each recording lies on the joint time axis the segments and the report use.
  j["recordings"] = nlohmann::json::array();
  for (size_t i = 0; i < recordings.size(); ++i) {
    const size_t first = log.flights() > 1 ? log.flight_starts[i] : 0;
    const size_t last = (log.flights() > 1 && i + 1 < recordings.size() ? log.flight_starts[i + 1] : log.size()) - 1;
    j["recordings"].push_back({{"file", recordings[i]}, {"t0", log.t[first]}, {"t1", log.t[last]},
                               {"coverage", mf::coverage_json(sources[i])}});
  }
  // A verdict drawn from data with holes says so next to it.
  mf::SourceReport all;
  all.join = sources.front().join;
  all.state = sources.front().state;
  j["warnings"] = nlohmann::json::array();
  for (size_t i = 0; i < recordings.size(); ++i) {
    all.airborne_s += sources[i].airborne_s, all.used_s += sources[i].used_s;
    if (sources[i].join != all.join) all.join = "mixed";
    if (sources[i].state != all.state) all.state = "mixed";
    for (const auto& w : sources[i].warnings) j["warnings"].push_back(recordings[i] + ": " + w);
  }
  j["coverage"] = mf::coverage_json(all);
  // The terminal gets the summary; the JSON goes to a file, or to stdout with --json - (and the
  // summary then to stderr, so that a pipe gets JSON only).
  const std::string text = mf::summary_text(d, all);
  if (json_path == "-") {
    std::fputs(text.c_str(), stderr);
    std::cout << j.dump(2) << '\n';
  } else {
    std::fputs(text.c_str(), stdout);
    if (int rc = write_json(j, json_path)) return rc;
  }
  if (!write_model.empty()) {
    auto fitted = nominal;
    fitted.effects = d.fitted;
    std::ofstream f(write_model);
    f << "# written by flight-fit from";
    for (const auto& r : recordings) f << " " << std::filesystem::path(r).filename().string();
    f << "\n"
      << flight::model::format_vehicle_model(fitted);
    if (!f) return std::fprintf(stderr, "flight-fit: cannot write %s\n", write_model.c_str()), 3;
  }
  if (!report_dir.empty())
    if (auto e = mf::write_report(d, j, report_dir); !e.empty()) return std::fprintf(stderr, "flight-fit: %s\n", e.c_str()), 3;
  return 0;
}
