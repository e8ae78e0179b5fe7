#pragma once
// Line charts on an RgbImage, for the host tools' figures: a panel with axes, tick labels and
// a title, then bands, lines and reference lines in data coordinates. Small on purpose: what
// the figures of this project need, drawn with png_io's kit and its 5x7 font.

#include <span>
#include <string>

#include "runtime/host/cli/png_io.hpp"

namespace erm::cli {

struct ChartRange {
  double lo = 0.0, hi = 1.0;
};

class Chart {
 public:
  // The panel occupies [x, x + width) x [y, y + height) of `image`, axes and labels included.
  Chart(RgbImage& image, int x, int y, int width, int height, ChartRange x_range, ChartRange y_range);

  void frame(const std::string& title, const std::string& x_label, const std::string& y_label);
  // A filled band between lo(x) and hi(x); the three spans have one value per point.
  void band(std::span<const double> xs, std::span<const double> lo, std::span<const double> hi, Rgb colour);
  // A polyline; points with a NaN y break it.
  void line(std::span<const double> xs, std::span<const double> ys, Rgb colour, int thickness = 2);
  void horizontal(double y, Rgb colour, bool dashed);
  void vertical(double x, Rgb colour, bool dashed);
  // A small legend entry at row `row` inside the top-right corner.
  void legend(int row, const std::string& text, Rgb colour);

  Point to_pixel(double x, double y) const;

 private:
  RgbImage& image_;
  int left_, top_, right_, bottom_;  // the plot area, inside the axes
  ChartRange x_, y_;
};

// Tick positions: about `target` round numbers (1, 2 or 5 times a power of ten) across the range.
double tick_step(ChartRange range, int target);

}  // namespace erm::cli
