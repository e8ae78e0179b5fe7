#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/json_writer.hpp"

using namespace erm::cli;

namespace {

JsonValue parse(const std::string& text) { return parse_json(text, "t.json"); }

// The InputError message parsing `text` gives (empty if it parses).
std::string parse_error(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

JsonValue round_trip(const JsonValue& v) {
  std::ostringstream out;
  {
    JsonWriter writer(out);
    write_json(writer, v);
  }
  return parse(out.str());
}

// The InputError message `f` throws (empty if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("parse_json builds the DOM, keeping object key order") {
  const JsonValue v = parse(R"( {"z": [1, 2.5, "s", true, false, null], "a": {}, "m": []} )");
  REQUIRE(v.kind() == JsonValue::Kind::object);
  const auto& members = v.object();
  REQUIRE(members.size() == 3);
  CHECK(members[0].first == "z");
  CHECK(members[1].first == "a");
  CHECK(members[2].first == "m");
  const auto& z = v.find("z")->array();
  REQUIRE(z.size() == 6);
  CHECK(z[0].number().exact_integer);
  CHECK(z[0].number().integer == 1);
  CHECK_FALSE(z[1].number().exact_integer);
  CHECK(z[1].number().value == 2.5);
  CHECK(z[2].string() == "s");
  CHECK(z[3].boolean());
  CHECK_FALSE(z[4].boolean());
  CHECK(z[5].is_null());
  CHECK(v.find("a")->object().empty());
  CHECK(v.find("m")->array().empty());
  CHECK(v.find("missing") == nullptr);
  CHECK_THROWS_AS(v.find("z")->string(), std::logic_error);
}

TEST_CASE("every kind of document round-trips through JsonWriter") {
  const char* documents[] = {
      "null",
      "true",
      "false",
      "0",
      "-0",
      "42",
      "-17",
      "3.25",
      "1e308",
      "1e-320",
      "9007199254740993",
      "-9223372036854775808",
      "18446744073709551616",
      "\"\"",
      "\"tab\\t quote\\\" nl\\n \\u0001 \\u00e9\"",
      "[]",
      "{}",
      "[[], [[]], {}]",
      R"({"name": "scenario", "obstacle": {"size": [1.5, 2, 0.25], "colour": [255, 0, 0]},
          "flags": [true, false, null], "nested": {"deep": {"deeper": [1, {"x": -2.5e-3}]}}})",
  };
  for (const char* text : documents) {
    INFO(text);
    const JsonValue v = parse(text);
    CHECK(round_trip(v) == v);
  }
}

TEST_CASE("DOM equality distinguishes what matters") {
  CHECK(parse("1.0") == parse("1"));                                          // same number, written differently
  CHECK_FALSE(parse("9007199254740993") == parse("9007199254740992"));        // same double, different integers
  CHECK_FALSE(parse(R"({"a": 1, "b": 2})") == parse(R"({"b": 2, "a": 1})"));  // order is kept
  CHECK_FALSE(parse("[1]") == parse("[1, 1]"));
  CHECK_FALSE(parse("\"1\"") == parse("1"));
  CHECK_FALSE(parse("null") == parse("false"));
}

TEST_CASE("numbers: sign of zero, range ends, subnormals, exact big integers") {
  const auto minus_zero = parse("-0").number();
  CHECK(minus_zero.value == 0.0);
  CHECK(std::signbit(minus_zero.value));
  CHECK(parse("-0.0").number().value == 0.0);
  CHECK(std::signbit(parse("-0.0").number().value));
  CHECK(parse("1e308").number().value == 1e308);
  CHECK(parse("1.7976931348623157e308").number().value == 1.7976931348623157e308);
  const double subnormal = parse("1e-320").number().value;
  CHECK(subnormal == 1e-320);
  CHECK(std::fpclassify(subnormal) == FP_SUBNORMAL);
  CHECK(parse("1e-400").number().value == 0.0);  // underflow rounds to zero, as strtod does
  CHECK(parse("2E+2").number().value == 200.0);

  const auto big = parse("9007199254740993").number();  // 2^53 + 1: no double holds it
  CHECK(big.exact_integer);
  CHECK(big.integer == 9007199254740993);
  CHECK(big.value == 9007199254740992.0);
  const auto max = parse("9223372036854775807").number();
  CHECK(max.exact_integer);
  CHECK(max.integer == INT64_MAX);
  const auto beyond = parse("9223372036854775808").number();  // past int64: a double only
  CHECK_FALSE(beyond.exact_integer);
  CHECK(beyond.value == 9223372036854775808.0);
  CHECK_FALSE(parse("1e3").number().exact_integer);
}

TEST_CASE("strings: escapes, unicode escapes with surrogate pairs, raw UTF-8") {
  CHECK(parse(R"("\"\\\/\b\f\n\r\t")").string() == "\"\\/\b\f\n\r\t");
  CHECK(parse(R"("\u0041\u00e9\u20AC")").string() == "A\xC3\xA9\xE2\x82\xAC");  // A é €
  CHECK(parse(R"("\ud83d\ude00")").string() == "\xF0\x9F\x98\x80");             // U+1F600 from a pair
  CHECK(parse(R"("\u0000")").string() == std::string(1, '\0'));
  CHECK(parse("\"\xC3\xA9\xF0\x9F\x98\x80\"").string() == "\xC3\xA9\xF0\x9F\x98\x80");  // raw UTF-8 kept
  CHECK(parse("\xEF\xBB\xBF[1]") == parse("[1]"));                                      // a byte-order mark is skipped
}

TEST_CASE("parse_json rejects malformed documents with line and column") {
  CHECK(parse_error("") == "t.json:1:1: expected a value");
  CHECK(parse_error("  \n ") == "t.json:2:2: expected a value");
  CHECK(parse_error("{\n  \"a\": 1\n  \"b\": 2\n}") == "t.json:3:3: expected ',' or '}' after object member");
  CHECK(parse_error("[1 2]") == "t.json:1:4: expected ',' or ']' after array element");
  CHECK(parse_error("{\"a\": 1,}") == "t.json:1:9: trailing comma before '}'");
  CHECK(parse_error("[1,\n ]") == "t.json:2:2: trailing comma before ']'");
  CHECK(parse_error("{1: 2}") == "t.json:1:2: expected a string key or '}'");
  CHECK(parse_error("{\"a\": 1, 2}") == "t.json:1:10: expected a string key");
  CHECK(parse_error("{\"a\" 1}") == "t.json:1:6: expected ':' after object key");
  CHECK(parse_error("{\"a\": 1, \"a\": 2}") == "t.json:1:10: duplicate key 'a'");
  CHECK(parse_error("[1] x") == "t.json:1:5: unexpected text after the JSON value");
  CHECK(parse_error("[1] [2]") == "t.json:1:5: unexpected text after the JSON value");
  CHECK(parse_error("[tru]") == "t.json:1:2: invalid literal (expected true, false or null)");
  CHECK(parse_error("[True]") == "t.json:1:2: expected a value");
  CHECK(parse_error("[1, // no\n 2]") == "t.json:1:5: expected a value");
  CHECK(parse_error("/* c */ 1") == "t.json:1:1: expected a value");
  CHECK(parse_error("{\"a\": 1") == "t.json:1:8: expected ',' or '}' after object member");
}

TEST_CASE("parse_json rejects malformed numbers") {
  CHECK(parse_error("01") == "t.json:1:1: leading zeros are not allowed");
  CHECK(parse_error("[-007]") == "t.json:1:3: leading zeros are not allowed");
  CHECK(parse_error("-") == "t.json:1:2: expected a digit after '-'");
  CHECK(parse_error("[-a]") == "t.json:1:3: expected a digit after '-'");
  CHECK(parse_error("1.") == "t.json:1:3: expected a digit after '.'");
  CHECK(parse_error("1.e5") == "t.json:1:3: expected a digit after '.'");
  CHECK(parse_error("1e") == "t.json:1:3: expected a digit in the exponent");
  CHECK(parse_error("1e+") == "t.json:1:4: expected a digit in the exponent");
  CHECK(parse_error("+1") == "t.json:1:1: expected a value");
  CHECK(parse_error(".5") == "t.json:1:1: expected a value");
  CHECK(parse_error("[1, 2e400]") == "t.json:1:5: number out of range: 2e400");
  CHECK(parse_error("-1e309") == "t.json:1:1: number out of range: -1e309");
  CHECK(parse_error("NaN") == "t.json:1:1: expected a value");
  CHECK(parse_error("0x10") == "t.json:1:2: unexpected text after the JSON value");
}

TEST_CASE("parse_json rejects malformed strings") {
  CHECK(parse_error("\"abc") == "t.json:1:1: unterminated string");
  CHECK(parse_error("[\"a\nb\"]") == "t.json:1:4: unescaped control character in string");
  CHECK(parse_error("\"a\tb\"") == "t.json:1:3: unescaped control character in string");
  CHECK(parse_error(R"("a\x")") == "t.json:1:3: invalid escape in string");
  CHECK(parse_error(R"("\u12G4")") == "t.json:1:2: expected 4 hex digits after \\u");
  CHECK(parse_error(R"("\u12")") == "t.json:1:2: expected 4 hex digits after \\u");
  CHECK(parse_error(R"("\ude00")") == "t.json:1:2: unpaired low surrogate in \\u escape");
  CHECK(parse_error(R"("\ud83d")") == "t.json:1:2: high surrogate not followed by a low surrogate");
  CHECK(parse_error(R"("\ud83dx")") == "t.json:1:2: high surrogate not followed by a low surrogate");
  CHECK(parse_error(R"("\ud83d\u0041")") == "t.json:1:8: high surrogate not followed by a low surrogate");
  CHECK(parse_error("\"\xFF\"") == "t.json:1:2: invalid UTF-8 in string");
  CHECK(parse_error("\"\xC0\xAF\"") == "t.json:1:2: invalid UTF-8 in string");          // overlong '/'
  CHECK(parse_error("\"\xED\xA0\x80\"") == "t.json:1:2: invalid UTF-8 in string");      // a raw surrogate
  CHECK(parse_error("\"\xF4\x90\x80\x80\"") == "t.json:1:2: invalid UTF-8 in string");  // > U+10FFFF
  CHECK(parse_error("\"\xC3\"") == "t.json:1:2: invalid UTF-8 in string");              // truncated sequence
  // Columns count code points: "é" is one column.
  CHECK(parse_error("[\"\xC3\xA9\", x]") == "t.json:1:7: expected a value");
}

TEST_CASE("nesting is limited to 256 levels") {
  const std::string ok = std::string(256, '[') + std::string(256, ']');
  CHECK(parse_error(ok).empty());
  const std::string deep = std::string(257, '[') + std::string(257, ']');
  CHECK(parse_error(deep) == "t.json:1:257: nesting deeper than 256 levels");
  std::string objects;
  for (int i = 0; i < 300; ++i) objects += "{\"a\":";
  CHECK(parse_error(objects) == "t.json:1:1281: nesting deeper than 256 levels");
}

TEST_CASE("read_json_file names the file") {
  const std::string path = "erm_test_json_value_read.json";
  {
    std::ofstream(path) << "{\n  \"a\": [1,]\n}\n";
  }
  CHECK(error_of([&] { read_json_file(path); }) == path + ":2:11: trailing comma before ']'");
  {
    std::ofstream(path) << "{\"a\": [1]}";
  }
  CHECK(read_json_file(path) == parse("{\"a\": [1]}"));
  std::remove(path.c_str());
  CHECK(error_of([&] { read_json_file(path); }) == path + ": cannot open file: No such file or directory");
}

TEST_CASE("read_json_file refuses a directory, a device and a file over the cap") {
  // A directory opens as an ifstream and reads as nothing; /dev/zero reads without end.
  CHECK(error_of([&] { read_json_file("/tmp"); }) == "/tmp: is a directory, not a file");
  CHECK(error_of([&] { read_json_file("/dev/zero"); }) == "/dev/zero: not a regular file");
  const std::string path = "erm_test_json_value_big.json";
  {
    std::ofstream out(path);
    out << "[";
    out.seekp(static_cast<std::streamoff>(kMaxJsonFileBytes));  // sparse: no time, no space
    out << "]";
  }
  CHECK(error_of([&] { read_json_file(path); }) ==
        path + ": " + std::to_string(kMaxJsonFileBytes + 1) + " bytes, over the limit of " +
            std::to_string(kMaxJsonFileBytes) + " for a JSON file");
  std::remove(path.c_str());
}

TEST_CASE("a byte-order mark inside a document shows in the message, not as nothing") {
  // At the start it is skipped; inside a key it would make "unknown field 'name'" look valid.
  const JsonValue doc = parse("\xEF\xBB\xBF{\"\xEF\xBB\xBFname\": 1}");
  CHECK(error_of([&] { JsonField(doc, "t.json").allow_only({"name"}); }) == "t.json: unknown field '\\u{feff}name'");
  CHECK(error_of([&] { JsonField(doc, "t.json").at("\xEF\xBB\xBFname").as_string(); }) ==
        "t.json: \\u{feff}name: expected a string, got a number");
  const std::string long_key(500, 'k');
  const JsonValue wide = parse("{\"" + long_key + "\": 1}");
  CHECK(error_of([&] { JsonField(wide, "t.json").allow_only({"name"}); }) ==
        "t.json: unknown field '" + std::string(80, 'k') + "…'");
}

TEST_CASE("JsonField reads typed values and names the file and field in errors") {
  const JsonValue doc = parse_json(R"({
    "name": "crossing",
    "obstacle": {"size": [1.5, "big", 35], "solid": true, "colour2": 1},
    "count": 3, "ratio": 2.5, "thousand": 1e3, "huge": 1e20, "none": null
  })",
                                   "scenario_1.json");
  const JsonField root(doc, "scenario_1.json");

  CHECK(root.at("name").as_string() == "crossing");
  CHECK(root.at("obstacle").at("size").index(0).as_number() == 1.5);
  CHECK(root.at("obstacle").at("solid").as_bool());
  CHECK(root.at("count").as_integer() == 3);
  CHECK(root.at("thousand").as_integer() == 1000);
  CHECK(root.at("count").integer_in(1, 3) == 3);
  CHECK(root.at("ratio").number_in(0.1, 20) == 2.5);
  CHECK(root.at("none").is_null());
  CHECK(root.at("obstacle").at("size").path() == "obstacle.size");

  const auto size = root.at("obstacle").at("size");
  CHECK(error_of([&] { size.index(1).as_number(); }) ==
        "scenario_1.json: obstacle.size[1]: expected a number, got a string");
  CHECK(error_of([&] { size.index(2).number_in(0.1, 20); }) ==
        "scenario_1.json: obstacle.size[2]: must be in [0.1, 20], got 35");
  CHECK(error_of([&] { size.index(3); }) == "scenario_1.json: obstacle.size: no element [3] (the array has 3)");
  CHECK(error_of([&] { size.expect_size(2); }) == "scenario_1.json: obstacle.size: expected 2 elements, got 3");
  CHECK(error_of([&] { root.at("obstacle").allow_only({"size", "solid", "colour"}); }) ==
        "scenario_1.json: obstacle: unknown field 'colour2'");
  CHECK(error_of([&] { root.at("obstacle").at("mass"); }) == "scenario_1.json: obstacle: missing field 'mass'");
  CHECK(error_of([&] { root.at("missing"); }) == "scenario_1.json: missing field 'missing'");
  CHECK(error_of([&] { root.at("ratio").as_integer(); }) == "scenario_1.json: ratio: expected an integer, got 2.5");
  CHECK(error_of([&] { root.at("huge").as_integer(); }) == "scenario_1.json: huge: expected an integer, got 1e+20");
  CHECK(error_of([&] { root.at("count").integer_in(5, 9); }) == "scenario_1.json: count: must be in [5, 9], got 3");
  CHECK(error_of([&] { root.at("name").as_bool(); }) == "scenario_1.json: name: expected a boolean, got a string");
  CHECK(error_of([&] { root.at("none").as_string(); }) == "scenario_1.json: none: expected a string, got null");
  CHECK(error_of([&] { root.at("name").at("x"); }) == "scenario_1.json: name: expected an object, got a string");
  CHECK(error_of([&] { root.index(0); }) == "scenario_1.json: expected an array, got an object");
  CHECK(error_of([&] { root.at("count").fail("must be even"); }) == "scenario_1.json: count: must be even");
}

TEST_CASE("JsonField: optional members and iteration") {
  const JsonValue doc = parse(R"({"a": 1, "b": {"c": [10, 20, 30]}})");
  const JsonField root(doc, "t.json");
  CHECK(root.has("a"));
  CHECK_FALSE(root.has("z"));
  CHECK_FALSE(root.find("z").has_value());
  REQUIRE(root.find("a").has_value());
  CHECK(root.find("a")->as_integer() == 1);

  const auto members = root.members();
  REQUIRE(members.size() == 2);
  CHECK(members[0].first == "a");
  CHECK(members[1].first == "b");
  CHECK(members[1].second.path() == "b");

  const auto elements = root.at("b").at("c").elements();
  REQUIRE(elements.size() == 3);
  CHECK(elements[2].as_integer() == 30);
  CHECK(elements[2].path() == "b.c[2]");
  CHECK(root.at("b").at("c").size() == 3);
  CHECK_NOTHROW(root.allow_only({"a", "b"}));
}
