#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace flight::modelfit {

namespace {

// One channel's residual over time, before (grey) and after (blue), decimated to at most 1500 points.
std::string svg_plot(const std::vector<double>& t, const double* before, const double* after, size_t n,
                     const std::string& title) {
  const double w = 900, h = 200;
  double lo = 0, hi = 0;
  for (size_t k = 0; k < n; ++k) lo = std::min({lo, before[k], after[k]}), hi = std::max({hi, before[k], after[k]});
  if (hi - lo <= 0) hi = lo + 1;
  const double t0 = t.front(), t1 = t.back() > t0 ? t.back() : t0 + 1;
  const size_t step = std::max<size_t>(1, n / 1500);
  auto line = [&](const double* y, const char* colour) {
    std::ostringstream s;
    s << "<polyline fill='none' stroke='" << colour << "' stroke-width='1' points='";
    for (size_t k = 0; k < n; k += step)
      s << (t[k] - t0) / (t1 - t0) * w << ',' << h - (y[k] - lo) / (hi - lo) * h << ' ';
    s << "'/>";
    return s.str();
  };
  std::ostringstream s;
  s << "<h3>" << title << "</h3><svg width='" << w << "' height='" << h << "' style='border:1px solid #ccc'>"
    << line(before, "#999") << line(after, "#1f6fd1") << "</svg><p>t = " << t0 << " .. " << t1 << " s, range "
    << lo << " .. " << hi << " (grey: nominal, blue: with the fitted effects; held-out, windowed)</p>";
  return s.str();
}

}  // namespace

std::string write_report(const Diagnosis& d, const nlohmann::json& summary, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return dir + ": " + ec.message();
  const auto path = std::filesystem::path(dir);
  std::ofstream(path / "summary.json") << summary.dump(2) << '\n';
  const size_t n = d.t.size();
  {
    std::ofstream csv(path / "residuals.csv");
    csv << "t";
    for (const auto& c : d.channels) csv << ',' << c << "_before," << c << "_after";
    csv << '\n';
    for (size_t k = 0; k < n; ++k) {
      csv << d.t[k];
      for (size_t c = 0; c < d.channels.size(); ++c) csv << ',' << d.before[c * n + k] << ',' << d.after[c * n + k];
      csv << '\n';
    }
  }
  std::ofstream html(path / "index.html");
  html << "<!doctype html><meta charset='utf-8'><title>flight-fit report</title><body style='font-family:sans-serif'>"
       << "<h1>flight-fit: " << (d.missing_physics ? "missing physics" : "no missing physics") << "</h1>";
  html << "<h2>Effects</h2><ul>";
  for (const auto& e : d.effects) {
    html << "<li><b>" << e.name << "</b>: " << e.formula << "<br>";
    for (const auto& [k, v] : e.params) html << k << " = " << v << " &plusmn; " << e.stderr_.at(k) << "; ";
    html << "</li>";
  }
  html << "</ul><h2>Held-out improvement: " << 100.0 * d.improvement << " %</h2><table border=1 cellpadding=3>"
       << "<tr><th>channel</th><th>RMSE before</th><th>RMSE after</th><th>noise floor (per sample)</th></tr>";
  for (const auto& c : d.channels)
    html << "<tr><td>" << c << "</td><td>" << d.rmse_before.at(c) << "</td><td>" << d.rmse_after.at(c) << "</td><td>"
         << d.noise_floor.at(c) << "</td></tr>";
  html << "</table><h2>Candidates</h2><table border=1 cellpadding=3><tr><th>round</th><th>effect</th><th>BIC gain</th>"
       << "<th>held-out chi2 gain</th><th>blocks improved</th><th>systematic residual removed</th><th>max z</th><th>accepted</th><th>note</th></tr>";
  for (const auto& c : d.candidates)
    html << "<tr><td>" << c.round << "</td><td>" << c.name << "</td><td>" << c.bic_gain << "</td><td>" << c.cv_gain
         << "</td><td>" << c.blocks_improved << "</td><td>" << c.window_gain << "</td><td>" << c.max_z << "</td><td>"
         << (c.accepted ? "yes" : "no") << "</td><td>" << c.note << "</td></tr>";
  html << "</table><h2>Mismatch</h2><ul>";
  for (const auto& m : d.mismatch)
    html << "<li>" << m.channel << ": " << m.segments.size() << " segment(s), " << 100.0 * m.fraction
         << " % of the flight, regime " << m.regime << " (AUC " << m.regime_auc << ")</li>";
  html << "</ul><h2>Residuals</h2>";
  for (size_t c = 0; c < d.channels.size() && n > 1; ++c)
    html << svg_plot(d.t, d.before.data() + c * n, d.after.data() + c * n, n, d.channels[c]);
  html << "</body>";
  return html ? "" : (path / "index.html").string() + ": write failed";
}

}  // namespace flight::modelfit
