#pragma once
// SVG pieces for line plots and bar charts (flight-sitl's flight plot, flight-design's
// robustness plot): a plot box mapping data to pixels, its axes with ticks, polylines thinned to
// the box's width, bars and text. Each returns SVG text to be written between svg_begin and
// svg_end. No dependency beyond the standard library.
#include <string>
#include <utility>
#include <vector>

namespace flight::plot {

struct Box {
  double x, y, w, h;      // pixels
  double x0, x1, y0, y1;  // data range
  [[nodiscard]] double px(double v) const { return x + (v - x0) / (x1 - x0) * w; }
  [[nodiscard]] double py(double v) const { return y + h - (v - y0) / (y1 - y0) * h; }
};

// Widens [lo, hi] by 6 % on each side (and to at least 1e-3 wide) so that lines clear the frame.
void pad_range(double& lo, double& hi);

// A polyline through the points, thinned to about two points per pixel column.
std::string polyline(const Box& b, const std::vector<std::pair<double, double>>& pts, const char* color, bool dashed,
                     double width = 1.5);

// Frame, ticks at round values on each axis (about five, with light grid lines), and the axis
// labels.
std::string axes(const Box& b, const std::string& xlabel, const std::string& ylabel);

// Round tick values inside [lo, hi]: multiples of 1, 2 or 5 times a power of ten, about `target`
// of them, so that a reader can tell the scale at a glance (0, 10, 20 s; not 5.47, 10.93, 16.4).
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
// A tick's label with as many decimals as the step between ticks needs ("0.002", "-0.004"), and
// never "-0".
std::string tick_label(double value, double step);

// A filled rectangle between data values (x0, y0) and (x1, y1) of the box.
std::string bar(const Box& b, double x0, double x1, double y0, double y1, const char* color);
// A line between data points of the box.
std::string line(const Box& b, double x0, double y0, double x1, double y1, const char* color, double width = 1.0);
// Text at pixel coordinates; `text` is escaped.
std::string text(double x, double y, const std::string& text, double size = 11, const char* anchor = "start",
                 const char* color = "#000");

std::string svg_begin(double width, double height);
std::string svg_end();
std::string escape(const std::string& s);

}  // namespace flight::plot
