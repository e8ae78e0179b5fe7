#include <catch2/catch.hpp>

#include <png.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/png_io.hpp"

using namespace erm::cli;

namespace {

// A file name unique to this process and test, removed when the test ends.
struct TempFile {
  explicit TempFile(const std::string& name)
      : path("/tmp/erm_test_png_" + std::to_string(::getpid()) + "_" + name) {}
  ~TempFile() { std::remove(path.c_str()); }
  std::string path;
};

// A deterministic pattern that exercises every channel value.
RgbImage pattern(int w, int h) {
  RgbImage image(w, h);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = static_cast<std::uint8_t>(i * 37 + 11);
  return image;
}

std::string error_of_read(const std::string& path) {
  try {
    read_png(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Writes a PNG of another kind than RGB8 with libpng itself.
void write_with_libpng(const std::string& path, png_uint_32 format, int w, int h,
                       const std::vector<std::uint8_t>& data, const std::vector<std::uint8_t>& colormap = {}) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(w);
  png.height = static_cast<png_uint_32>(h);
  png.format = format;
  png.colormap_entries = static_cast<png_uint_32>(colormap.size() / 3);
  REQUIRE(png_image_write_to_file(&png, path.c_str(), 0, data.data(), 0,
                                  colormap.empty() ? nullptr : colormap.data()));
}

int count_not(const RgbImage& image, Rgb background) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) n += image.at(x, y) == background ? 0 : 1;
  }
  return n;
}

}  // namespace

TEST_CASE("write_png then read_png gives the same pixels") {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{64, 64}, std::pair{7, 3}}) {
    INFO(w << "x" << h);
    const TempFile file("roundtrip.png");
    const RgbImage image = pattern(w, h);
    write_png(file.path, image);
    CHECK(read_png(file.path) == image);
  }
}

TEST_CASE("read_png names the path in its errors") {
  const TempFile missing("missing.png");
  const std::string missing_error = error_of_read(missing.path);
  CHECK(missing_error.rfind(missing.path + ": ", 0) == 0);

  const TempFile text("not_a_png.png");
  std::ofstream(text.path) << "this is not a PNG file\n";
  const std::string text_error = error_of_read(text.path);
  CHECK(text_error.rfind(text.path + ": ", 0) == 0);

  const TempFile good("whole.png");
  write_png(good.path, pattern(64, 64));
  std::ifstream in(good.path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const TempFile truncated("truncated.png");
  std::ofstream(truncated.path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  const std::string truncated_error = error_of_read(truncated.path);
  CHECK(truncated_error.rfind(truncated.path + ": ", 0) == 0);
  INFO(missing_error << "\n"
                     << text_error << "\n"
                     << truncated_error);
  CHECK(truncated_error.size() > truncated.path.size() + 2);  // libpng said something
}

TEST_CASE("gray and palette PNGs read as RGB") {
  const TempFile gray_file("gray.png");
  write_with_libpng(gray_file.path, PNG_FORMAT_GRAY, 3, 2, {0, 100, 255, 7, 8, 9});
  const RgbImage gray = read_png(gray_file.path);
  REQUIRE(gray.width == 3);
  REQUIRE(gray.height == 2);
  CHECK(gray.at(0, 0) == Rgb{0, 0, 0});
  CHECK(gray.at(1, 0) == Rgb{100, 100, 100});
  CHECK(gray.at(2, 0) == Rgb{255, 255, 255});
  CHECK(gray.at(2, 1) == Rgb{9, 9, 9});

  const TempFile palette_file("palette.png");
  const std::vector<std::uint8_t> colormap = {255, 0, 0, 0, 255, 0, 10, 20, 30};
  write_with_libpng(palette_file.path, PNG_FORMAT_RGB_COLORMAP, 2, 2, {0, 1, 2, 0}, colormap);
  const RgbImage palette = read_png(palette_file.path);
  CHECK(palette.at(0, 0) == Rgb{255, 0, 0});
  CHECK(palette.at(1, 0) == Rgb{0, 255, 0});
  CHECK(palette.at(0, 1) == Rgb{10, 20, 30});
  CHECK(palette.at(1, 1) == Rgb{255, 0, 0});

  const TempFile alpha_file("alpha.png");
  write_with_libpng(alpha_file.path, PNG_FORMAT_RGBA, 2, 1, {10, 20, 30, 255, 200, 200, 200, 0});
  const RgbImage alpha = read_png(alpha_file.path);
  CHECK(alpha.at(0, 0) == Rgb{10, 20, 30});  // opaque: unchanged
  CHECK(alpha.at(1, 0) == Rgb{0, 0, 0});     // transparent: the black background
}

TEST_CASE("scale_nearest repeats each pixel in a block") {
  const RgbImage image = pattern(3, 2);
  const RgbImage big = scale_nearest(image, 4);
  REQUIRE(big.width == 12);
  REQUIRE(big.height == 8);
  for (int y = 0; y < big.height; ++y) {
    for (int x = 0; x < big.width; ++x) REQUIRE(big.at(x, y) == image.at(x / 4, y / 4));
  }
  CHECK(scale_nearest(image, 1) == image);
  CHECK_THROWS_AS(scale_nearest(image, 0), std::invalid_argument);
}

TEST_CASE("drawing primitives hit the pixels expected and clip at the edges") {
  const Rgb black{0, 0, 0};
  const Rgb red{255, 0, 0};

  RgbImage rect(10, 10, black);
  fill_rect(rect, 2, 3, 4, 5, red);
  CHECK(rect.at(2, 3) == red);
  CHECK(rect.at(5, 7) == red);
  CHECK(rect.at(6, 7) == black);
  CHECK(rect.at(5, 8) == black);
  CHECK(rect.at(1, 3) == black);
  CHECK(count_not(rect, black) == 20);
  fill_rect(rect, -5, -5, 100, 100, red);  // clipped, not out of bounds
  CHECK(count_not(rect, black) == 100);

  RgbImage line(10, 10, black);
  draw_line(line, {1, 2}, {8, 6}, red);
  CHECK(line.at(1, 2) == red);
  CHECK(line.at(8, 6) == red);
  CHECK(count_not(line, black) == 8);  // one pixel per column of the major axis
  RgbImage steep(10, 10, black);
  draw_line(steep, {7, 9}, {5, 0}, red);
  CHECK(steep.at(7, 9) == red);
  CHECK(steep.at(5, 0) == red);
  CHECK(count_not(steep, black) == 10);
  RgbImage clipped(4, 4, black);
  draw_line(clipped, {-10, 1}, {10, 1}, red);
  CHECK(count_not(clipped, black) == 4);

  RgbImage poly(10, 10, black);
  const Point corners[] = {{0, 0}, {9, 0}, {9, 9}};
  draw_polyline(poly, corners, red);
  CHECK(count_not(poly, black) == 19);
  CHECK(poly.at(9, 9) == red);

  RgbImage circle(11, 11, black);
  fill_circle(circle, {5, 5}, 3, red);
  CHECK(circle.at(5, 5) == red);
  CHECK(circle.at(8, 5) == red);
  CHECK(circle.at(5, 2) == red);
  CHECK(circle.at(9, 5) == black);
  CHECK(circle.at(8, 8) == black);        // the corner of the bounding box is outside
  CHECK(count_not(circle, black) == 29);  // lattice points with dx² + dy² ≤ 9
}

TEST_CASE("draw_text draws inside its box only") {
  const Rgb white{255, 255, 255};
  const Rgb ink{0, 0, 200};
  for (const std::string text : {"0123456789", "ABCDEFGHIJKLMNOPQRSTUVWXYZ", "e = 1.5e-3 (99%): a/b, +1", "~"}) {
    INFO(text);
    for (const int scale : {1, 2}) {
      const int x0 = 3;
      const int y0 = 4;
      const int w = text_width(text, scale);
      RgbImage image(w + 2 * x0, 7 * scale + 2 * y0, white);
      draw_text(image, x0, y0, text, ink, scale);
      int inside = 0;
      for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
          const bool in_box = x >= x0 && x < x0 + w && y >= y0 && y < y0 + 7 * scale;
          if (image.at(x, y) == ink) {
            REQUIRE(in_box);
            ++inside;
          }
        }
      }
      CHECK(inside > 0);
    }
  }
  // Every character is drawn (none falls back to the box) and they differ from one another.
  const std::string glyphs = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.,-+:%()/=";
  std::vector<RgbImage> drawn;
  for (const char c : glyphs) {
    RgbImage image(5, 7, white);
    draw_text(image, 0, 0, std::string(1, c), ink);
    drawn.push_back(image);
  }
  RgbImage unknown(5, 7, white);
  draw_text(unknown, 0, 0, "~", ink);
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    INFO(glyphs[i]);
    CHECK_FALSE(drawn[i] == unknown);
    for (std::size_t j = i + 1; j < drawn.size(); ++j) CHECK_FALSE(drawn[i] == drawn[j]);
  }
  RgbImage lower(5, 7, white);
  draw_text(lower, 0, 0, "q", ink);
  CHECK(lower == drawn[glyphs.find('Q')]);
  RgbImage space(5, 7, white);
  draw_text(space, 0, 0, " ", ink);
  CHECK(count_not(space, white) == 0);
  CHECK(text_width("", 1) == 0);
  CHECK(text_width("ab", 3) == 33);
}

namespace {

void put_u32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFF);
}

void put_chunk(std::string& out, const char* type, const std::string& data) {
  put_u32(out, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  out += body;
  put_u32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

// A PNG of a few dozen bytes whose header claims width x height (grey, 1 bit); its IDAT holds
// almost nothing, so only a reader that trusts the header before decoding pays for the size.
std::string claimed_png(std::uint32_t width, std::uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put_u32(ihdr, width);
  put_u32(ihdr, height);
  ihdr += std::string("\x01\x00\x00\x00\x00", 5);  // bit depth 1, grey, deflate, no filter, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));  // an empty zlib stream
  put_chunk(png, "IEND", "");
  return png;
}

}  // namespace

TEST_CASE("read_png refuses an image by its header, before decoding or allocating it") {
  // 16384 x 16384 would be 805 MB of RGB; the file is 70 bytes.
  const TempFile huge("huge.png");
  std::ofstream(huge.path, std::ios::binary) << claimed_png(16384, 16384);
  CHECK(error_of_read(huge.path) == huge.path + ": 16384x16384 pixels, over the limit of 16777216");
  // The camera's size: anything but 64 x 64 is refused on the header.
  const TempFile big("big.png");
  std::ofstream(big.path, std::ios::binary) << claimed_png(128, 128);
  std::string problem;
  try {
    read_png(big.path, [](int w, int h) { return w == 64 && h == 64 ? std::string() : "not 64x64"; });
  } catch (const InputError& e) {
    problem = e.what();
  }
  CHECK(problem == big.path + ": not 64x64");
  CHECK(error_of_read("/tmp") == "/tmp: is a directory, not a file");
}

TEST_CASE("read_png refuses an IDAT stream that goes on past the image, without inflating it all") {
  // A 64 x 64 RGBA image (64 rows of a filter byte and 256 bytes), then 64 MiB more of zeros in
  // the same zlib stream: a few hundred kilobytes of file that libpng would inflate to the end.
  std::string raw(64 * 257, '\0');
  std::string zeros(1 << 20, '\0');
  z_stream z{};
  REQUIRE(deflateInit(&z, 9) == Z_OK);
  std::string compressed(1 << 20, '\0');
  z.next_out = reinterpret_cast<Bytef*>(compressed.data());
  z.avail_out = static_cast<uInt>(compressed.size());
  z.next_in = reinterpret_cast<Bytef*>(raw.data());
  z.avail_in = static_cast<uInt>(raw.size());
  REQUIRE(deflate(&z, Z_NO_FLUSH) == Z_OK);
  for (int i = 0; i < 64; ++i) {
    z.next_in = reinterpret_cast<Bytef*>(zeros.data());
    z.avail_in = static_cast<uInt>(zeros.size());
    REQUIRE(deflate(&z, Z_NO_FLUSH) == Z_OK);
  }
  REQUIRE(deflate(&z, Z_FINISH) == Z_STREAM_END);
  compressed.resize(z.total_out);
  deflateEnd(&z);
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put_u32(ihdr, 64);
  put_u32(ihdr, 64);
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8 bits, RGBA, deflate, no filter, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", compressed);
  put_chunk(png, "IEND", "");
  const TempFile bomb("bomb.png");
  std::ofstream(bomb.path, std::ios::binary) << png;
  CHECK(error_of_read(bomb.path) == bomb.path + ": IDAT: more image data than 64x64 pixels need (16448 bytes)");
  // The same image with its stream ending where the image does reads.
  z = z_stream{};
  REQUIRE(deflateInit(&z, 9) == Z_OK);
  std::string exact(1 << 16, '\0');
  z.next_out = reinterpret_cast<Bytef*>(exact.data());
  z.avail_out = static_cast<uInt>(exact.size());
  z.next_in = reinterpret_cast<Bytef*>(raw.data());
  z.avail_in = static_cast<uInt>(raw.size());
  REQUIRE(deflate(&z, Z_FINISH) == Z_STREAM_END);
  exact.resize(z.total_out);
  deflateEnd(&z);
  std::string good = "\x89PNG\r\n\x1a\n";
  put_chunk(good, "IHDR", ihdr);
  put_chunk(good, "IDAT", exact);
  put_chunk(good, "IEND", "");
  const TempFile fine("fine.png");
  std::ofstream(fine.path, std::ios::binary) << good;
  CHECK(read_png(fine.path).width == 64);
}

TEST_CASE("write_png never removes what was at the path when the write fails") {
  // libpng's png_image_write_to_file unlinks its output on failure; as root that removed a
  // device node given as --out. A full disk is simulated with a private copy of /dev/full.
  const TempFile full("full");
  if (::mknod(full.path.c_str(), S_IFCHR | 0600, makedev(1, 7)) != 0) {
    WARN("cannot mknod a copy of /dev/full here (not root?): skipped");
    return;
  }
  std::string problem;
  try {
    write_png(full.path, pattern(64, 64));
  } catch (const InputError& e) {
    problem = e.what();
  }
  CHECK(problem.rfind(full.path + ": ", 0) == 0);
  struct stat st {};
  REQUIRE(::stat(full.path.c_str(), &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
}

TEST_CASE("fit_text cuts a label to a width with '..'") {
  CHECK(fit_text("3 garbage container B", 1000, 2) == "3 garbage container B");
  const std::string cut = fit_text("3 an obstacle type far too long for one tile B", 64, 1);
  CHECK(text_width(cut, 1) <= 64);
  CHECK(cut == "3 an obs..");  // ten characters: 6 x 10 - 1 = 59 pixels
  CHECK(fit_text("abc", 5, 1) == "");
}
