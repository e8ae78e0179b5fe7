// libFuzzer target for the PNG reader (runtime/host/cli/png_io.hpp, read_png; libpng and zlib
// underneath, and the project's own bounds: the file size, kMaxPngPixels, the caller's
// check_size, and the IDAT stream inflated and bounded before libpng decodes it). Camera frames
// and pictures given to the host tools are outside data. Whatever the file, read_png returns an
// image or throws cli::InputError -- one line, naming the file -- and nothing else happens: no
// other exception, crash, sanitizer report, leak, or a run away with memory or time. An image it
// returns is the header's promise: width x height x 3 bytes, at least 1 x 1, at most
// kMaxPngPixels, passing the caller's check. Written again with write_png (RGB8) it reads back
// to the same pixels (for images up to 256 x 256, to keep runs short).
//
// The input: byte 0 bit 0 passes a check_size that refuses images over 512 x 512 (the tools'
// kind of check), else none; the rest is the file, written to a scratch file per run (removed
// after it; so is the written copy).
// Seeds (corpus_png/): small PNGs of every colour type and bit depth libpng reads (gray 1/8/16,
// RGB 8/16, palette with and without transparency, gray-alpha, RGBA, Adam7 interlaced), and
// cut or bent ones (truncated IDAT, a bad CRC, IHDR of 0 x 0 and oversized, surplus IDAT data).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "runtime/host/cli/number_file.hpp"  // InputError
#include "runtime/host/cli/png_io.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void check_message(const erm::cli::InputError& e, const std::string& path) {
  const std::string what = e.what();
  if (what.find('\n') != std::string::npos) erm::fuzz::fail("an InputError that is not one line", what);
  if (what.compare(0, path.size(), path) != 0) erm::fuzz::fail("an InputError that does not name the file", what);
}

std::string at_most_512(int w, int h) { return w > 512 || h > 512 ? "over 512 x 512 (the fuzz target's limit)" : ""; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::function<std::string(int, int)> check = (data[0] & 1) != 0 ? at_most_512 : std::function<std::string(int, int)>{};
  const erm::fuzz::ScratchFile file("png", ".png", data + 1, size - 1);
  erm::cli::RgbImage image;
  try {
    image = erm::cli::read_png(file.path(), check);
  } catch (const erm::cli::InputError& e) {
    check_message(e, file.path());
    return 0;
  }
  ERM_FUZZ_CHECK(image.width >= 1 && image.height >= 1);
  ERM_FUZZ_CHECK(static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(image.height) <= erm::cli::kMaxPngPixels);
  ERM_FUZZ_CHECK(image.pixels.size() == static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3);
  if (check) ERM_FUZZ_CHECK(check(image.width, image.height).empty());
  if (image.width > 256 || image.height > 256) return 0;

  const erm::fuzz::ScratchFile copy("png-copy", ".png", nullptr, 0);
  erm::cli::write_png(copy.path(), image);
  erm::cli::RgbImage again;
  try {
    again = erm::cli::read_png(copy.path());
  } catch (const erm::cli::InputError& e) {
    erm::fuzz::fail("write_png's file does not read back", e.what());
  }
  ERM_FUZZ_CHECK(again == image);
  return 0;
}
