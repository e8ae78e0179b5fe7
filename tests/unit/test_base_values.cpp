// hal/base's value types and codecs: Expected (value or message), little-endian fields,
// format_number (shortest round trip), against independent references (strtod, known bytes).

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "hal/base/expected.hpp"
#include "hal/base/little_endian.hpp"
#include "hal/base/message_text.hpp"

using namespace erm::base;

TEST_CASE("Expected: a value, or one message, never both") {
  const Expected<int> seven = 7;
  REQUIRE(seven.ok());
  CHECK(seven.value() == 7);
  CHECK(seven.error().empty());
  const auto failed = Expected<int>::failure("cfg:3: detector.ule: not set");
  REQUIRE_FALSE(failed.ok());
  CHECK(failed.error() == "cfg:3: detector.ule: not set");
  // A move-only value is taken out whole.
  auto owned = Expected<std::unique_ptr<int>>::success(std::make_unique<int>(4));
  const std::unique_ptr<int> taken = std::move(owned).take();
  REQUIRE(taken);
  CHECK(*taken == 4);
}

TEST_CASE("little-endian fields: the bytes are the same on any host") {
  const std::uint8_t bytes[8] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08};
  CHECK(load_le<std::uint16_t>(bytes) == 0x0201u);
  CHECK(load_le<std::uint32_t>(bytes) == 0x04030201u);
  CHECK(load_le<std::uint64_t>(bytes) == 0x0807060504030201u);
  std::uint8_t out[4] = {};
  store_le<std::uint32_t>(0xA1B2C3D4u, out);
  CHECK((out[0] == 0xD4 && out[1] == 0xC3 && out[2] == 0xB2 && out[3] == 0xA1));
  // IEEE 754: 1.0f is 0x3F800000, stored low byte first.
  store_f32_le(1.0f, out);
  CHECK((out[0] == 0x00 && out[1] == 0x00 && out[2] == 0x80 && out[3] == 0x3F));
  CHECK(load_f32_le(out) == 1.0f);
  std::uint8_t wide[8] = {};
  store_le<std::uint64_t>(0x1122334455667788u, wide);
  CHECK((wide[0] == 0x88 && wide[7] == 0x11));
  store_f32_le(-2.0f, out);
  CHECK((out[0] == 0 && out[1] == 0 && out[2] == 0 && out[3] == 0xC0));
}

TEST_CASE("format_number: the shortest text that reads back to the same double") {
  CHECK(format_number(0.1) == "0.1");
  CHECK(format_number(40.0) == "40");
  CHECK(format_number(-2.5e-7) == "-2.5e-07");
  CHECK(format_number(std::numeric_limits<double>::infinity()) == "inf");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  for (int i = 0; i < 2000; ++i) {
    const double v = std::pow(10.0, exponent(rng)) * (i % 2 ? -1.0 : 1.0);
    const std::string text = format_number(v);
    INFO(text);
    CHECK(std::strtod(text.c_str(), nullptr) == v);  // the independent reader
    CHECK(text.size() <= 24);
  }
}

TEST_CASE("message text: values from input are escaped and cut") {
  CHECK(quote("bo") == "'bo'");
  CHECK(echo("a\nb") == "a\\nb");
  CHECK(echo("\xEF\xBB\xBF"
             "detector.ule") == "\\u{feff}detector.ule");
  const std::string long_value(1000, 'x');
  CHECK(echo(long_value).size() < 100);
}
