#include "flight/plot/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace flight::plot {

void pad_range(double& lo, double& hi) {
  if (hi - lo < 1e-3) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = 0.06 * (hi - lo);
  lo -= pad;
  hi += pad;
}

std::string polyline(const Box& b, const std::vector<std::pair<double, double>>& pts, const char* color, bool dashed,
                     double width) {
  std::ostringstream o;
  o << "<polyline fill='none' stroke='" << color << "' stroke-width='" << width << "'"
    << (dashed ? " stroke-dasharray='5,3'" : "") << " points='";
  // Thin to about two points per pixel column: a 50 s flight at 500 Hz is 25 000 samples.
  const size_t stride = std::max<size_t>(1, pts.size() / static_cast<size_t>(std::max(1.0, b.w * 2)));
  for (size_t i = 0; i < pts.size(); i += stride) o << b.px(pts[i].first) << ',' << b.py(pts[i].second) << ' ';
  o << "'/>\n";
  return o.str();
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 2) return ticks;
  // The 1-2-5 step whose count of ticks in range comes nearest the target (the larger on a tie).
  const double mag = std::pow(10.0, std::floor(std::log10((hi - lo) / target)));
  double step = mag;
  double best = 1e9;
  for (double scale : {0.1, 1.0, 10.0})
    for (double m : {1.0, 2.0, 5.0}) {
      const double s = m * mag * scale;
      const double count = std::floor(hi / s + 1e-9) - std::ceil(lo / s - 1e-9) + 1.0;
      const double off = std::abs(count - target);
      if (count >= 2 && off <= best) {
        best = off;
        step = s;
      }
    }
  // Counted from an integer multiple of the step, so that 0 is a tick whenever it is in range.
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) ticks.push_back(k * step);
  return ticks;
}

std::string tick_label(double value, double step) {
  const int decimals = step > 0.0 ? std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))) : 2;
  if (std::abs(value) < 0.5 * step) value = 0.0;  // -0.000 is 0
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

std::string axes(const Box& b, const std::string& xlabel, const std::string& ylabel) {
  std::ostringstream o;
  o << "<rect x='" << b.x << "' y='" << b.y << "' width='" << b.w << "' height='" << b.h
    << "' fill='none' stroke='#444'/>\n";
  const auto xt = nice_ticks(std::min(b.x0, b.x1), std::max(b.x0, b.x1));
  const auto yt = nice_ticks(std::min(b.y0, b.y1), std::max(b.y0, b.y1));
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 1.0, ys = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double vx : xt)
    o << "<text x='" << b.px(vx) << "' y='" << b.y + b.h + 14 << "' font-size='10' text-anchor='middle'>"
      << tick_label(vx, xs) << "</text>\n";
  for (double vy : yt) {
    o << "<text x='" << b.x - 4 << "' y='" << b.py(vy) + 3 << "' font-size='10' text-anchor='end'>" << tick_label(vy, ys)
      << "</text>\n";
    o << "<line x1='" << b.x << "' x2='" << b.x + b.w << "' y1='" << b.py(vy) << "' y2='" << b.py(vy)
      << "' stroke='#eee'/>\n";
  }
  o << "<text x='" << b.x + b.w / 2 << "' y='" << b.y + b.h + 28 << "' font-size='11' text-anchor='middle'>"
    << escape(xlabel) << "</text>\n";
  o << "<text x='" << b.x - 36 << "' y='" << b.y + b.h / 2 << "' font-size='11' text-anchor='middle' transform='rotate(-90 "
    << b.x - 36 << ' ' << b.y + b.h / 2 << ")'>" << escape(ylabel) << "</text>\n";
  return o.str();
}

std::string bar(const Box& b, double x0, double x1, double y0, double y1, const char* color) {
  std::ostringstream o;
  const double l = std::min(b.px(x0), b.px(x1)), t = std::min(b.py(y0), b.py(y1));
  o << "<rect x='" << l << "' y='" << t << "' width='" << std::abs(b.px(x1) - b.px(x0)) << "' height='"
    << std::abs(b.py(y1) - b.py(y0)) << "' fill='" << color << "'/>\n";
  return o.str();
}

std::string line(const Box& b, double x0, double y0, double x1, double y1, const char* color, double width) {
  std::ostringstream o;
  o << "<line x1='" << b.px(x0) << "' y1='" << b.py(y0) << "' x2='" << b.px(x1) << "' y2='" << b.py(y1) << "' stroke='"
    << color << "' stroke-width='" << width << "'/>\n";
  return o.str();
}

std::string text(double x, double y, const std::string& s, double size, const char* anchor, const char* color) {
  std::ostringstream o;
  o << "<text x='" << x << "' y='" << y << "' font-size='" << size << "' text-anchor='" << anchor << "' fill='" << color
    << "'>" << escape(s) << "</text>\n";
  return o.str();
}

std::string svg_begin(double width, double height) {
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
    << "' font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  return o.str();
}

std::string svg_end() { return "</svg>\n"; }

std::string escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    switch (c) {
      case '<': r += "&lt;"; break;
      case '>': r += "&gt;"; break;
      case '&': r += "&amp;"; break;
      case '\'': r += "&apos;"; break;
      default: r += c;
    }
  }
  return r;
}

}  // namespace flight::plot
