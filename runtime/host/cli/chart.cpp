#include "runtime/host/cli/chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace erm::cli {
namespace {

constexpr Rgb kAxis{60, 60, 60};
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kText{30, 30, 30};

std::string tick_label(double v, double step) {
  char text[32];
  std::snprintf(text, sizeof text, step >= 1.0 ? "%.0f" : step >= 0.1 ? "%.1f"
                                                                      : "%.2f",
                v);
  return text;
}

}  // namespace

double tick_step(ChartRange range, int target) {
  const double raw = (range.hi - range.lo) / std::max(1, target);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) return m * power;
  return 10.0 * power;
}

Chart::Chart(RgbImage& image, int x, int y, int width, int height, ChartRange x_range, ChartRange y_range)
    : image_(image), left_(x + 40), top_(y + 18), right_(x + width - 8), bottom_(y + height - 26), x_(x_range), y_(y_range) {
  if (x_.hi <= x_.lo) x_.hi = x_.lo + 1.0;
  if (y_.hi <= y_.lo) y_.hi = y_.lo + 1.0;
}

Point Chart::to_pixel(double x, double y) const {
  const double fx = (x - x_.lo) / (x_.hi - x_.lo), fy = (y - y_.lo) / (y_.hi - y_.lo);
  return {left_ + static_cast<int>(std::lround(fx * (right_ - left_))),
          bottom_ - static_cast<int>(std::lround(fy * (bottom_ - top_)))};
}

void Chart::frame(const std::string& title, const std::string& x_label, const std::string& y_label) {
  fill_rect(image_, left_, top_, right_ - left_ + 1, bottom_ - top_ + 1, {255, 255, 255});
  const double xs = tick_step(x_, 6), ys = tick_step(y_, 5);
  for (double v = std::ceil(x_.lo / xs) * xs; v <= x_.hi + 1e-9; v += xs) {
    const Point p = to_pixel(v, y_.lo);
    draw_line(image_, {p.x, top_}, {p.x, bottom_}, kGrid);
    const std::string t = tick_label(v, xs);
    draw_text(image_, p.x - text_width(t) / 2, bottom_ + 4, t, kText);
  }
  for (double v = std::ceil(y_.lo / ys) * ys; v <= y_.hi + 1e-9; v += ys) {
    const Point p = to_pixel(x_.lo, v);
    draw_line(image_, {left_, p.y}, {right_, p.y}, kGrid);
    const std::string t = tick_label(v, ys);
    draw_text(image_, left_ - 4 - text_width(t), p.y - 3, t, kText);
  }
  draw_line(image_, {left_, bottom_}, {right_, bottom_}, kAxis);
  draw_line(image_, {left_, top_}, {left_, bottom_}, kAxis);
  draw_text(image_, left_, top_ - 12, title, kText);
  draw_text(image_, (left_ + right_ - text_width(x_label)) / 2, bottom_ + 15, x_label, kText);
  draw_text(image_, left_ - 36, top_ - 12, y_label, kText);
}

void Chart::band(std::span<const double> xs, std::span<const double> lo, std::span<const double> hi, Rgb colour) {
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    if (std::isnan(lo[k]) || std::isnan(hi[k]) || std::isnan(lo[k + 1]) || std::isnan(hi[k + 1])) continue;
    const Point a = to_pixel(xs[k], 0.0), b = to_pixel(xs[k + 1], 0.0);
    for (int px = std::min(a.x, b.x); px <= std::max(a.x, b.x); ++px) {
      const double t = a.x == b.x ? 0.0 : static_cast<double>(px - a.x) / (b.x - a.x);
      const double l = std::clamp(lo[k] + t * (lo[k + 1] - lo[k]), y_.lo, y_.hi);
      const double h = std::clamp(hi[k] + t * (hi[k + 1] - hi[k]), y_.lo, y_.hi);
      const int y_top = to_pixel(0.0, h).y, y_bottom = to_pixel(0.0, l).y;
      if (px >= left_ && px <= right_) fill_rect(image_, px, y_top, 1, y_bottom - y_top + 1, colour);
    }
  }
}

void Chart::line(std::span<const double> xs, std::span<const double> ys, Rgb colour, int thickness) {
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    if (std::isnan(ys[k]) || std::isnan(ys[k + 1])) continue;
    const Point a = to_pixel(xs[k], std::clamp(ys[k], y_.lo, y_.hi));
    const Point b = to_pixel(xs[k + 1], std::clamp(ys[k + 1], y_.lo, y_.hi));
    for (int d = 0; d < thickness; ++d) draw_line(image_, {a.x, a.y - d}, {b.x, b.y - d}, colour);
  }
}

void Chart::horizontal(double y, Rgb colour, bool dashed) {
  if (y < y_.lo || y > y_.hi) return;
  const int py = to_pixel(0.0, y).y;
  for (int px = left_; px <= right_; ++px)
    if (!dashed || (px - left_) % 8 < 5) image_.set(px, py, colour);
}

void Chart::vertical(double x, Rgb colour, bool dashed) {
  if (x < x_.lo || x > x_.hi) return;
  const int px = to_pixel(x, 0.0).x;
  for (int py = top_; py <= bottom_; ++py)
    if (!dashed || (py - top_) % 8 < 5) image_.set(px, py, colour);
}

void Chart::legend(int row, const std::string& text, Rgb colour) {
  const int w = text_width(text);
  const int x = right_ - w - 20, y = top_ + 4 + row * 11;
  fill_rect(image_, x - 2, y - 2, w + 22, 11, {255, 255, 255});
  fill_rect(image_, x, y + 2, 12, 3, colour);
  draw_text(image_, x + 16, y, text, kText);
}

}  // namespace erm::cli
