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

// Points (x, y) of two series against one x, as a scatter with axes' ranges printed; at most about
// 1500 points each. diagonal: draw y = x (predicted against recorded).
std::string svg_scatter(const std::vector<double>& x, const std::vector<const double*>& ys, const std::vector<const char*>& colours,
                        const std::vector<uint8_t>& valid, const std::string& title, const std::string& x_label,
                        const std::string& y_label, bool diagonal) {
  const double w = 420, h = 300;
  const size_t n = x.size();
  double xlo = HUGE_VAL, xhi = -HUGE_VAL, ylo = HUGE_VAL, yhi = -HUGE_VAL;
  for (size_t k = 0; k < n; ++k) {
    if (!valid[k]) continue;
    xlo = std::min(xlo, x[k]), xhi = std::max(xhi, x[k]);
    for (const double* y : ys) ylo = std::min(ylo, y[k]), yhi = std::max(yhi, y[k]);
  }
  if (!(xhi > xlo)) xhi = xlo + 1;
  if (!(yhi > ylo)) yhi = ylo + 1;
  if (diagonal) xlo = ylo = std::min(xlo, ylo), xhi = yhi = std::max(xhi, yhi);
  auto px = [&](double v) { return (v - xlo) / (xhi - xlo) * w; };
  auto py = [&](double v) { return h - (v - ylo) / (yhi - ylo) * h; };
  const size_t step = std::max<size_t>(1, n / 1500);
  std::ostringstream s;
  s << "<div style='display:inline-block;margin:4px'><h4>" << title << "</h4><svg width='" << w << "' height='" << h
    << "' style='border:1px solid #ccc'>";
  if (diagonal) s << "<line x1='0' y1='" << h << "' x2='" << w << "' y2='0' stroke='#c33' stroke-width='1'/>";
  for (size_t i = 0; i < ys.size(); ++i)
    for (size_t k = 0; k < n; k += step)
      if (valid[k]) s << "<circle cx='" << px(x[k]) << "' cy='" << py(ys[i][k]) << "' r='1' fill='" << colours[i] << "'/>";
  s << "</svg><br><small>x: " << x_label << " " << xlo << " .. " << xhi << "; y: " << y_label << " " << ylo << " .. "
    << yhi << "</small></div>";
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
  // Residual against the variable of the regime that singles out each channel's mismatch.
  html << "<h2>Residual against the regime</h2><p>grey: nominal, blue: with the fitted effects (held-out, windowed)</p>";
  for (const auto& m : d.mismatch) {
    const auto c = static_cast<size_t>(std::find(d.channels.begin(), d.channels.end(), m.channel) - d.channels.begin());
    // A mismatch no regime singles out (present throughout) is shown against time.
    const std::string var = m.regime_variable.empty() ? "time_s" : m.regime_variable;
    const auto g = d.regimes.find(var);
    if (c >= d.channels.size() || g == d.regimes.end() || g->second.size() != n || d.valid.size() != n) continue;
    html << svg_scatter(g->second, {d.before.data() + c * n, d.after.data() + c * n}, {"#999", "#1f6fd1"}, d.valid,
                        m.channel + " against " + var + " (" + m.regime + ")", var,
                        "residual", false);
  }
  // Predicted against recorded: on the diagonal where the model is right.
  if (d.measured.size() == d.channels.size() * n && d.predicted_after.size() == d.measured.size() && d.valid.size() == n) {
    html << "<h2>Predicted against recorded</h2><p>held-out prediction with the fitted effects; red: y = x</p>";
    for (size_t c = 0; c < d.channels.size(); ++c) {
      const std::vector<double> rec(d.measured.begin() + static_cast<std::ptrdiff_t>(c * n),
                                    d.measured.begin() + static_cast<std::ptrdiff_t>((c + 1) * n));
      html << svg_scatter(rec, {d.predicted_after.data() + c * n}, {"#1f6fd1"}, d.valid, d.channels[c], "recorded",
                          "predicted", true);
    }
  }
  html << "</body>";
  return html ? "" : (path / "index.html").string() + ": write failed";
}

}  // namespace flight::modelfit
