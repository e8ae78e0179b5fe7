#pragma once
// PNG files and a tiny drawing kit for the host tools' pictures: camera frames scaled up for
// people, and plots with axes, lines, markers and labels. Host-side only: allocates and throws.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hal/types/image.hpp"

namespace erm::cli {

using hal::Rgb;

// RGB8, row-major, height × width × 3 (HWC, like hal::Image).
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  RgbImage() = default;
  RgbImage(int w, int h, Rgb background = {});  // throws std::invalid_argument if w or h < 0

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  Rgb at(int x, int y) const;     // precondition: contains(x, y)
  void set(int x, int y, Rgb c);  // outside the image: ignored, so drawing clips
  friend bool operator==(const RgbImage&, const RgbImage&) = default;
};

// Errors throw InputError "path: libpng's message". The file is encoded in memory and written
// through an AtomicOutput: a failed write leaves whatever was at `path` as it was.
void write_png(const std::string& path, const RgbImage& image);

// Any PNG libpng reads (gray, palette, 16-bit, with alpha) comes back as RGB8 in sRGB; an
// alpha channel is composited over black, as a camera frame has no transparency. The header
// (IHDR) is read before any pixel is decoded or allocated: a file over kMaxPngFileBytes, an
// image over kMaxPngPixels, or one `check_size(width, height)` finds a problem with (it returns
// the problem, "" if none) is refused with "path: problem".
inline constexpr std::uint64_t kMaxPngPixels = 1u << 24;  // 4096 x 4096
RgbImage read_png(const std::string& path, const std::function<std::string(int, int)>& check_size = {});

// Each pixel becomes a factor × factor block (factor ≥ 1, else std::invalid_argument).
RgbImage scale_nearest(const RgbImage& image, int factor);

// Drawing, clipped to the image.
struct Point {
  int x = 0;
  int y = 0;
};
void fill_rect(RgbImage& image, int x, int y, int w, int h, Rgb c);
void draw_line(RgbImage& image, Point from, Point to, Rgb c);  // both endpoints drawn
void draw_polyline(RgbImage& image, std::span<const Point> points, Rgb c);
void fill_circle(RgbImage& image, Point centre, int radius, Rgb c);

// A 5×7 bitmap font: digits, letters (lower case drawn as upper case), space and . , - + : % ( ) / =;
// any other character draws as a hollow box. Each character advances 6 × scale pixels; (x, y)
// is the top-left of the first, and the text is 7 × scale pixels tall.
void draw_text(RgbImage& image, int x, int y, std::string_view text, Rgb c, int scale = 1);
int text_width(std::string_view text, int scale = 1);  // without the trailing gap
// `text` cut to at most `max_width` pixels at `scale`, ending ".." where it was cut (the font
// has no ellipsis); "" if not even that fits.
std::string fit_text(std::string_view text, int max_width, int scale = 1);

}  // namespace erm::cli
