#include "flight_plot.hpp"
#include "heli_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "flight/plot/svg.hpp"

namespace flight::sitl {

using plot::axes;
using plot::Box;
using plot::polyline;

namespace {

void range(double& lo, double& hi) { plot::pad_range(lo, hi); }

}  // namespace

std::string write_flight_plot(const std::string& path, const std::vector<Sample>& samples,
                              const std::vector<PhaseMetrics>& phases, const std::string& title) {
  std::ofstream f(path);
  if (!f) return "cannot write plot '" + path + "'";
  const double W = 1100, H = 760;
  f << plot::svg_begin(W, H) << "<text x='20' y='24' font-size='15'>" << title << "</text>\n"
    << "<text x='20' y='42' font-size='11' fill='#555'>solid: flown (truth)   dashed: reference tracked by flightd</text>\n";
  if (samples.empty()) return {};

  // Top view.
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, tmin = samples.front().t_s, tmax = samples.back().t_s;
  double zmin = 1e9, zmax = -1e9;
  for (const auto& s : samples) {
    for (const auto* p : {&s.position, &s.reference}) {
      xmin = std::min(xmin, (*p)[0]);
      xmax = std::max(xmax, (*p)[0]);
      ymin = std::min(ymin, (*p)[1]);
      ymax = std::max(ymax, (*p)[1]);
      zmin = std::min(zmin, (*p)[2]);
      zmax = std::max(zmax, (*p)[2]);
    }
  }
  range(xmin, xmax);
  range(ymin, ymax);
  range(zmin, zmax);
  const double span = std::max(xmax - xmin, ymax - ymin);
  Box top{70, 70, 300, 300, xmin, xmin + span, ymin, ymin + span};
  f << axes(top, "x (m)", "y (m)");
  std::vector<std::pair<double, double>> fly, ref;
  for (const auto& s : samples) {
    fly.emplace_back(s.position[0], s.position[1]);
    ref.emplace_back(s.reference[0], s.reference[1]);
  }
  f << polyline(top, ref, "#999", true) << polyline(top, fly, "#1f77b4", false);

  // x, y, z against time.
  const char* names[3] = {"x (m)", "y (m)", "z (m)"};
  const char* colors[3] = {"#1f77b4", "#2ca02c", "#d62728"};
  for (int k = 0; k < 3; ++k) {
    double lo = k == 0 ? xmin : k == 1 ? ymin : zmin, hi = k == 0 ? xmax : k == 1 ? ymax : zmax;
    Box b{470, 70 + k * 220.0, 600, 170, tmin, tmax, lo, hi};
    f << axes(b, k == 2 ? "t (s)" : "", names[k]);
    for (const auto& p : phases) {
      if (p.samples == 0) continue;
      f << "<line x1='" << b.px(p.start_s) << "' x2='" << b.px(p.start_s) << "' y1='" << b.y << "' y2='" << b.y + b.h
        << "' stroke='#bbb' stroke-dasharray='2,2'/>\n";
      if (k == 0)
        f << "<text x='" << b.px(p.start_s) + 3 << "' y='" << b.y + 11 << "' font-size='10' fill='#666'>" << p.name
          << "</text>\n";
    }
    std::vector<std::pair<double, double>> a, r;
    for (const auto& s : samples) {
      a.emplace_back(s.t_s, s.position[k]);
      r.emplace_back(s.t_s, s.reference[k]);
    }
    f << polyline(b, r, "#999", true) << polyline(b, a, colors[k], false);
  }
  // Phase table under the top view.
  double y = 430;
  f << "<text x='20' y='" << y << "' font-size='12' font-weight='bold'>phase      rms (cm)   max (cm)   overshoot   settling</text>\n";
  for (const auto& p : phases) {
    y += 18;
    std::ostringstream line;
    line.setf(std::ios::fixed);
    line.precision(1);
    line << p.name << " : " << p.rms_m * 100 << " / " << p.max_m * 100;
    if (p.is_step) line << "   " << p.overshoot_pct << " %   " << p.settling_s << " s";
    f << "<text x='20' y='" << y << "' font-size='12'>" << line.str() << "</text>\n";
  }
  f << plot::svg_end();
  return f ? std::string() : "error writing plot '" + path + "'";
}

std::string write_formation_plot(const std::string& path, const std::vector<VehicleTrack>& vehicles,
                                 const std::vector<std::pair<double, double>>& separation, double safety_m,
                                 const std::string& title) {
  std::ofstream f(path);
  if (!f) return "cannot write plot '" + path + "'";
  const double W = 1100, H = 760;
  static const char* colors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='20' y='24' font-size='15'>" << title << "</text>\n";
  for (size_t v = 0; v < vehicles.size(); ++v)
    f << "<text x='" << 20 + 110 * v << "' y='42' font-size='12' fill='" << colors[v % 10] << "'>" << vehicles[v].name
      << (v == 0 ? " (master)" : "") << "</text>\n";
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, tmin = 1e18, tmax = -1e18;
  for (const auto& v : vehicles)
    for (const auto& [t, p] : v.points) {
      xmin = std::min(xmin, p[0]);
      xmax = std::max(xmax, p[0]);
      ymin = std::min(ymin, p[1]);
      ymax = std::max(ymax, p[1]);
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
    }
  if (tmax < tmin) {
    f << "</svg>\n";
    return {};
  }
  range(xmin, xmax);
  range(ymin, ymax);
  const double span = std::max(xmax - xmin, ymax - ymin);
  Box top{70, 70, 300, 300, xmin, xmin + span, ymin, ymin + span};
  f << axes(top, "x (m)", "y (m)");
  for (size_t v = 0; v < vehicles.size(); ++v) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& [t, p] : vehicles[v].points) pts.emplace_back(p[0], p[1]);
    f << polyline(top, pts, colors[v % 10], false);
  }
  // y and x against time, every vehicle.
  for (int k = 0; k < 2; ++k) {
    const int axis = k == 0 ? 1 : 0;
    Box b{470, 70 + k * 220.0, 600, 170, tmin, tmax, axis == 1 ? ymin : xmin, axis == 1 ? ymax : xmax};
    f << axes(b, "", axis == 1 ? "y (m)" : "x (m)");
    for (size_t v = 0; v < vehicles.size(); ++v) {
      std::vector<std::pair<double, double>> pts;
      for (const auto& [t, p] : vehicles[v].points) pts.emplace_back(t, p[axis]);
      f << polyline(b, pts, colors[v % 10], false);
    }
  }
  // The smallest distance between any two, and the safety distance.
  double smax = safety_m;
  for (const auto& [t, d] : separation) smax = std::max(smax, d);
  Box b{470, 510, 600, 170, tmin, tmax, 0.0, smax * 1.1};
  f << axes(b, "t (s)", "min separation (m)");
  f << "<line x1='" << b.x << "' x2='" << b.x + b.w << "' y1='" << b.py(safety_m) << "' y2='" << b.py(safety_m)
    << "' stroke='#d62728' stroke-dasharray='5,3'/>\n"
    << "<text x='" << b.x + 4 << "' y='" << b.py(safety_m) - 4 << "' font-size='10' fill='#d62728'>safety distance "
    << safety_m << " m</text>\n";
  f << polyline(b, separation, "#000", false);
  f << "</svg>\n";
  return f ? std::string() : "error writing plot '" + path + "'";
}

std::string write_attitude_plot(const std::string& path, const std::vector<AttitudeSample>& samples,
                                const std::vector<AxisStepMetrics>& steps, const std::string& title) {
  std::ofstream f(path);
  if (!f) return "cannot write plot '" + path + "'";
  const double W = 900, H = 560;
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H << "' font-family='sans-serif'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='20' y='24' font-size='15'>" << title << "</text>\n"
    << "<text x='20' y='42' font-size='11' fill='#555'>solid: flown (truth)   dashed: the step file's reference</text>\n";
  if (samples.empty()) return {};
  const double tmin = samples.front().t_s, tmax = samples.back().t_s;
  const char* names[2] = {"pitch (rad)", "yaw (rad)"};
  const char* colors[2] = {"#1f77b4", "#d62728"};
  for (int k = 0; k < 2; ++k) {
    double lo = 1e9, hi = -1e9;
    std::vector<std::pair<double, double>> a, r;
    for (const auto& s : samples) {
      const double y = k == 0 ? s.pitch : s.yaw, ref = k == 0 ? s.ref_pitch : s.ref_yaw;
      lo = std::min({lo, y, ref});
      hi = std::max({hi, y, ref});
      a.emplace_back(s.t_s, y);
      r.emplace_back(s.t_s, ref);
    }
    range(lo, hi);
    Box b{80, 70 + k * 230.0, 780, 180, tmin, tmax, lo, hi};
    f << axes(b, k == 1 ? "t (s)" : "", names[k]);
    for (const auto& m : steps) {
      f << "<line x1='" << b.px(m.t_s) << "' x2='" << b.px(m.t_s) << "' y1='" << b.y << "' y2='" << b.y + b.h
        << "' stroke='#bbb' stroke-dasharray='2,2'/>\n";
      if ((m.axis == "pitch") == (k == 0)) {
        std::ostringstream label;
        label.setf(std::ios::fixed);
        label.precision(1);
        label << m.name << ": " << m.overshoot_pct << " %, settling " << m.settling_s << " s";
        f << "<text x='" << b.px(m.t_s) + 3 << "' y='" << b.y + 11 << "' font-size='10' fill='#666'>" << label.str()
          << "</text>\n";
      }
    }
    f << polyline(b, r, "#999", true) << polyline(b, a, colors[k], false);
  }
  f << "</svg>\n";
  return f ? std::string() : "error writing plot '" + path + "'";
}

}  // namespace flight::sitl
