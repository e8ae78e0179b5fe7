#include "runtime/host/cli/png_io.hpp"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {

RgbImage::RgbImage(int w, int h, Rgb background) : width(w), height(h) {
  if (w < 0 || h < 0) throw std::invalid_argument("RgbImage: negative size");
  pixels.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    pixels[i] = background.r;
    pixels[i + 1] = background.g;
    pixels[i + 2] = background.b;
  }
}

namespace {

std::size_t offset(const RgbImage& image, int x, int y) {
  return (static_cast<std::size_t>(y) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(x)) * 3;
}

}  // namespace

Rgb RgbImage::at(int x, int y) const {
  const std::size_t i = offset(*this, x, y);
  return {pixels[i], pixels[i + 1], pixels[i + 2]};
}

void RgbImage::set(int x, int y, Rgb c) {
  if (!contains(x, y)) return;
  const std::size_t i = offset(*this, x, y);
  pixels[i] = c.r;
  pixels[i + 1] = c.g;
  pixels[i + 2] = c.b;
}

// libpng's simplified API reports errors through png_image::message rather than longjmp, so no
// C++ frame is ever jumped over. Not png_image_write_to_file: on failure it removes `path`,
// whatever that was (as root, a device node).
void write_png(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path + ": cannot write an empty image");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> encoded(PNG_IMAGE_PNG_SIZE_MAX(png));
  png_alloc_size_t size = encoded.size();
  if (!png_image_write_to_memory(&png, encoded.data(), &size, 0, image.pixels.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw InputError(path + ": " + message);
  }
  AtomicOutput out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(encoded.data()), static_cast<std::streamsize>(size));
  out.commit();
}

namespace {

std::uint32_t be32(const std::string& b, std::size_t at) {
  return (std::uint32_t{static_cast<std::uint8_t>(b[at])} << 24) | (std::uint32_t{static_cast<std::uint8_t>(b[at + 1])} << 16) |
         (std::uint32_t{static_cast<std::uint8_t>(b[at + 2])} << 8) | std::uint32_t{static_cast<std::uint8_t>(b[at + 3])};
}

// The filtered image data IHDR's geometry needs: a filter byte and the packed pixels per row,
// over the seven Adam7 passes when interlaced.
std::uint64_t image_data_bytes(std::uint32_t width, std::uint32_t height, int bit_depth, int colour_type, bool interlaced) {
  const int channels = colour_type == 2 ? 3 : colour_type == 4 ? 2
                                          : colour_type == 6   ? 4
                                                               : 1;
  const std::uint64_t bits = static_cast<std::uint64_t>(channels) * static_cast<std::uint64_t>(bit_depth);
  const auto rows = [&](std::uint64_t w, std::uint64_t h) { return w == 0 || h == 0 ? 0 : h * (1 + (w * bits + 7) / 8); };
  if (!interlaced) return rows(width, height);
  static constexpr int kPass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4}, {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  std::uint64_t total = 0;
  for (const auto& p : kPass) {  // x0, y0, dx, dy
    const std::uint64_t w = width > static_cast<std::uint32_t>(p[0]) ? (width - static_cast<std::uint32_t>(p[0]) + static_cast<std::uint32_t>(p[2]) - 1) / static_cast<std::uint32_t>(p[2]) : 0;
    const std::uint64_t h = height > static_cast<std::uint32_t>(p[1]) ? (height - static_cast<std::uint32_t>(p[1]) + static_cast<std::uint32_t>(p[3]) - 1) / static_cast<std::uint32_t>(p[3]) : 0;
    total += rows(w, h);
  }
  return total;
}

// libpng inflates an IDAT stream to its end even when the image has long been complete: 64 MB
// of compressed zeros cost minutes of CPU. Here the stream is inflated first, its output counted,
// and refused as soon as it gives more than the image needs. "" when it does not.
std::string idat_problem(const std::string& bytes) {
  constexpr std::size_t kSignature = 8;
  if (bytes.size() < kSignature + 25 || bytes.compare(12, 4, "IHDR") != 0) return {};  // libpng says what is wrong
  const std::uint64_t expected = image_data_bytes(be32(bytes, 16), be32(bytes, 20), static_cast<std::uint8_t>(bytes[24]),
                                                  static_cast<std::uint8_t>(bytes[25]), bytes[28] != 0);
  if (expected == 0 || expected > std::uint64_t{kMaxPngPixels} * 8 + (1u << 20)) return {};  // the size check refuses it
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return "zlib: " + std::string(z.msg ? z.msg : "cannot start");
  // Inflated into a small scratch buffer, counted, thrown away: no allocation of the image's size.
  std::array<std::uint8_t, 1 << 16> scratch{};
  std::string problem;
  int status = Z_OK;
  for (std::size_t at = kSignature; at + 12 <= bytes.size() && status == Z_OK && problem.empty();) {
    const std::uint32_t length = be32(bytes, at);
    if (length > bytes.size() - at - 12) break;  // a truncated chunk: libpng's to report
    if (bytes.compare(at + 4, 4, "IDAT") == 0) {
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data() + at + 8));
      z.avail_in = length;
      while (z.avail_in > 0 && status == Z_OK && problem.empty()) {
        z.next_out = scratch.data();
        z.avail_out = static_cast<uInt>(scratch.size());
        status = inflate(&z, Z_NO_FLUSH);
        if (z.total_out > expected)
          problem = "IDAT: more image data than " + std::to_string(be32(bytes, 16)) + "x" + std::to_string(be32(bytes, 20)) +
                    " pixels need (" + std::to_string(expected) + " bytes)";
      }
    }
    at += 12 + length;
  }
  inflateEnd(&z);
  return problem;
}

}  // namespace

RgbImage read_png(const std::string& path, const std::function<std::string(int, int)>& check_size) {
  const std::string bytes = read_file_text(path, kMaxPngFileBytes, "a PNG file");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
    const std::string message = png.message;
    png_image_free(&png);
    throw InputError(path + ": " + message);
  }
  png.format = PNG_FORMAT_RGB;
  const auto refuse = [&](const std::string& problem) {
    png_image_free(&png);
    throw InputError(path + ": " + problem);
  };
  if (check_size && png.width <= 1u << 30 && png.height <= 1u << 30) {  // the caller's check first: it says more
    if (const std::string problem = check_size(static_cast<int>(png.width), static_cast<int>(png.height)); !problem.empty())
      refuse(problem);
  }
  const std::uint64_t pixels = std::uint64_t{png.width} * png.height;
  if (pixels > kMaxPngPixels)
    refuse(std::to_string(png.width) + "x" + std::to_string(png.height) + " pixels, over the limit of " +
           std::to_string(kMaxPngPixels));
  if (const std::string problem = idat_problem(bytes); !problem.empty()) refuse(problem);  // before libpng inflates it all
  RgbImage image(static_cast<int>(png.width), static_cast<int>(png.height));
  const png_color black{0, 0, 0};
  if (!png_image_finish_read(&png, &black, image.pixels.data(), 0, nullptr)) {
    const std::string message = png.message;
    png_image_free(&png);
    throw InputError(path + ": " + message);
  }
  return image;
}

RgbImage scale_nearest(const RgbImage& image, int factor) {
  if (factor < 1) throw std::invalid_argument("scale_nearest: factor must be at least 1");
  RgbImage out(image.width * factor, image.height * factor);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) out.set(x, y, image.at(x / factor, y / factor));
  }
  return out;
}

void fill_rect(RgbImage& image, int x, int y, int w, int h, Rgb c) {
  const int x0 = std::max(x, 0);
  const int y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image.width);
  const int y1 = std::min(y + h, image.height);
  for (int j = y0; j < y1; ++j) {
    for (int i = x0; i < x1; ++i) image.set(i, j, c);
  }
}

// Bresenham: integer steps, every octant, both endpoints included.
void draw_line(RgbImage& image, Point from, Point to, Rgb c) {
  const int dx = std::abs(to.x - from.x);
  const int dy = -std::abs(to.y - from.y);
  const int sx = from.x < to.x ? 1 : -1;
  const int sy = from.y < to.y ? 1 : -1;
  int error = dx + dy;
  Point p = from;
  while (true) {
    image.set(p.x, p.y, c);
    if (p.x == to.x && p.y == to.y) return;
    const int twice = 2 * error;
    if (twice >= dy) {
      error += dy;
      p.x += sx;
    }
    if (twice <= dx) {
      error += dx;
      p.y += sy;
    }
  }
}

void draw_polyline(RgbImage& image, std::span<const Point> points, Rgb c) {
  if (points.size() == 1) image.set(points[0].x, points[0].y, c);
  for (std::size_t i = 1; i < points.size(); ++i) draw_line(image, points[i - 1], points[i], c);
}

void fill_circle(RgbImage& image, Point centre, int radius, Rgb c) {
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if (dx * dx + dy * dy <= radius * radius) image.set(centre.x + dx, centre.y + dy, c);
    }
  }
}

namespace {

// One glyph: seven rows, top first; bit 4 is the leftmost of the five columns.
struct Glyph {
  char c;
  std::array<std::uint8_t, 7> rows;
};

constexpr Glyph kFont[] = {
    {'0', {0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110}},
    {'1', {0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'2', {0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111}},
    {'3', {0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110}},
    {'4', {0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010}},
    {'5', {0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110}},
    {'6', {0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110}},
    {'7', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000}},
    {'8', {0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110}},
    {'9', {0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100}},
    {'A', {0b01110, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'B', {0b11110, 0b10001, 0b10001, 0b11110, 0b10001, 0b10001, 0b11110}},
    {'C', {0b01110, 0b10001, 0b10000, 0b10000, 0b10000, 0b10001, 0b01110}},
    {'D', {0b11100, 0b10010, 0b10001, 0b10001, 0b10001, 0b10010, 0b11100}},
    {'E', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b11111}},
    {'F', {0b11111, 0b10000, 0b10000, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'G', {0b01110, 0b10001, 0b10000, 0b10111, 0b10001, 0b10001, 0b01111}},
    {'H', {0b10001, 0b10001, 0b10001, 0b11111, 0b10001, 0b10001, 0b10001}},
    {'I', {0b01110, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110}},
    {'J', {0b00111, 0b00010, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100}},
    {'K', {0b10001, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0b10001}},
    {'L', {0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b10000, 0b11111}},
    {'M', {0b10001, 0b11011, 0b10101, 0b10101, 0b10001, 0b10001, 0b10001}},
    {'N', {0b10001, 0b10001, 0b11001, 0b10101, 0b10011, 0b10001, 0b10001}},
    {'O', {0b01110, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'P', {0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000, 0b10000}},
    {'Q', {0b01110, 0b10001, 0b10001, 0b10001, 0b10101, 0b10010, 0b01101}},
    {'R', {0b11110, 0b10001, 0b10001, 0b11110, 0b10100, 0b10010, 0b10001}},
    {'S', {0b01111, 0b10000, 0b10000, 0b01110, 0b00001, 0b00001, 0b11110}},
    {'T', {0b11111, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100}},
    {'U', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01110}},
    {'V', {0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100}},
    {'W', {0b10001, 0b10001, 0b10001, 0b10101, 0b10101, 0b10101, 0b01010}},
    {'X', {0b10001, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0b10001}},
    {'Y', {0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0b00100, 0b00100}},
    {'Z', {0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b11111}},
    {' ', {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b00000}},
    {'.', {0b00000, 0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b01100}},
    {',', {0b00000, 0b00000, 0b00000, 0b00000, 0b01100, 0b00100, 0b01000}},
    {'-', {0b00000, 0b00000, 0b00000, 0b11111, 0b00000, 0b00000, 0b00000}},
    {'+', {0b00000, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0b00000}},
    {':', {0b00000, 0b01100, 0b01100, 0b00000, 0b01100, 0b01100, 0b00000}},
    {'%', {0b11000, 0b11001, 0b00010, 0b00100, 0b01000, 0b10011, 0b00011}},
    {'(', {0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010}},
    {')', {0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000}},
    {'/', {0b00000, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b00000}},
    {'=', {0b00000, 0b00000, 0b11111, 0b00000, 0b11111, 0b00000, 0b00000}},
};

constexpr std::array<std::uint8_t, 7> kUnknown = {0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111};

const std::array<std::uint8_t, 7>& glyph(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const auto& g : kFont) {
    if (g.c == c) return g.rows;
  }
  return kUnknown;
}

}  // namespace

void draw_text(RgbImage& image, int x, int y, std::string_view text, Rgb c, int scale) {
  for (const char ch : text) {
    const auto& rows = glyph(ch);
    for (int row = 0; row < 7; ++row) {
      for (int column = 0; column < 5; ++column) {
        if (rows[static_cast<std::size_t>(row)] & (0b10000 >> column)) {
          fill_rect(image, x + column * scale, y + row * scale, scale, scale, c);
        }
      }
    }
    x += 6 * scale;
  }
}

int text_width(std::string_view text, int scale) {
  if (text.empty()) return 0;
  return (6 * static_cast<int>(text.size()) - 1) * scale;
}

std::string fit_text(std::string_view text, int max_width, int scale) {
  if (text_width(text, scale) <= max_width) return std::string(text);
  for (std::size_t keep = text.size(); keep-- > 0;) {
    std::string cut(text.substr(0, keep));
    while (!cut.empty() && cut.back() == ' ') cut.pop_back();  // "type for.." rather than "type for .."
    cut += "..";
    if (text_width(cut, scale) <= max_width) return cut;
  }
  return "";
}

}  // namespace erm::cli
