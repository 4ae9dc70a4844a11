#include "flight/plot/svg.hpp"

#include <algorithm>
#include <cmath>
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

std::string axes(const Box& b, const std::string& xlabel, const std::string& ylabel) {
  std::ostringstream o;
  o << "<rect x='" << b.x << "' y='" << b.y << "' width='" << b.w << "' height='" << b.h
    << "' fill='none' stroke='#444'/>\n";
  for (int i = 0; i <= 4; ++i) {
    const double vx = b.x0 + (b.x1 - b.x0) * i / 4, vy = b.y0 + (b.y1 - b.y0) * i / 4;
    o << "<text x='" << b.px(vx) << "' y='" << b.y + b.h + 14 << "' font-size='10' text-anchor='middle'>"
      << std::round(vx * 100) / 100 << "</text>\n";
    o << "<text x='" << b.x - 4 << "' y='" << b.py(vy) + 3 << "' font-size='10' text-anchor='end'>"
      << std::round(vy * 100) / 100 << "</text>\n";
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
