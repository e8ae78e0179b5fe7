// libFuzzer target for the host tools' JSON reader (runtime/host/cli/json_value.hpp): scenario
// files, model cards, thresholds and safetensors headers all come through parse_json. Whatever
// the bytes, it must return a DOM or throw cli::InputError -- no other exception, no crash, no
// out-of-bounds read (a truncated escape or UTF-8 sequence at the end of the text), no undefined
// behaviour, no leak, no stack exhaustion (nesting is capped at 256) -- and its message is one
// line starting with the source name ("fuzz.json:LINE:COLUMN: ..."). A DOM it returns is what it
// read: written back with write_json it parses again to an equal DOM, and from the second
// writing on the text is a fixpoint. JsonField, the checked view every loader uses, throws only InputError
// (one line, naming the source) for any node and any accessor, and as_integer agrees with its
// documented rule (an exact int64 literal, or an integral double within +-2^53).
//
// The input is the JSON text itself. Seeds (corpus_json/): the project's JSON files trimmed
// (thresholds, a scenario, a model card, a safetensors header) and edge cases of RFC 8259.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

#include "runtime/host/cli/json_value.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using erm::cli::InputError;
using erm::cli::JsonField;
using erm::cli::JsonValue;

void check_message(const InputError& e, std::string_view source) {
  const std::string what = e.what();
  if (what.find('\n') != std::string::npos) erm::fuzz::fail("an InputError that is not one line", what);
  if (what.compare(0, source.size(), source) != 0) erm::fuzz::fail("an InputError that does not name its source", what);
}

std::string written(const JsonValue& v) {
  std::ostringstream out;
  {
    erm::cli::JsonWriter w(out);
    erm::cli::write_json(w, v);
  }
  return out.str();
}

JsonValue reparse(const std::string& text) {
  try {
    return erm::cli::parse_json(text, "written");
  } catch (const InputError& e) {
    erm::fuzz::fail("write_json's text does not parse", std::string(e.what()) + "\n" + text);
  }
}

// Every accessor on every node: a value or an InputError, never anything else.
template <class F>
void expect_value_or_input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    check_message(e, "fuzz.json");
  }
}

void walk(const JsonField& f, int budget) {
  const JsonValue& v = f.value();
  expect_value_or_input_error([&] { (void)f.as_bool(); });
  expect_value_or_input_error([&] { (void)f.as_string(); });
  expect_value_or_input_error([&] { (void)f.number_in(-1.0, 1.0); });
  expect_value_or_input_error([&] { (void)f.integer_in(-1000, 1000); });
  expect_value_or_input_error([&] { (void)f.at("format"); });
  expect_value_or_input_error([&] { f.allow_only({"format", "id", "locations"}); });
  expect_value_or_input_error([&] { (void)f.expect_size(3); });
  expect_value_or_input_error([&] { (void)f.index(1); });
  if (v.kind() == JsonValue::Kind::number) {
    const JsonValue::Number& n = v.number();
    const bool integral = n.exact_integer || (n.value == std::floor(n.value) && std::fabs(n.value) <= 9007199254740992.0);
    bool got = false;
    std::int64_t i = 0;
    try {
      i = f.as_integer();
      got = true;
    } catch (const InputError& e) {
      check_message(e, "fuzz.json");
    }
    ERM_FUZZ_CHECK(got == integral);
    if (got && n.exact_integer) ERM_FUZZ_CHECK(i == n.integer);
    if (got && !n.exact_integer) ERM_FUZZ_CHECK(static_cast<double>(i) == n.value);
    ERM_FUZZ_CHECK(std::isfinite(n.value));
  }
  if (budget <= 0) return;
  if (v.kind() == JsonValue::Kind::array) {
    for (const JsonField& e : f.elements()) walk(e, budget - 1);
  } else if (v.kind() == JsonValue::Kind::object) {
    for (const auto& [key, member] : f.members()) {
      ERM_FUZZ_CHECK(f.has(key));
      walk(member, budget - 1);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  JsonValue doc;
  try {
    doc = erm::cli::parse_json(text, "fuzz.json");
  } catch (const InputError& e) {
    check_message(e, "fuzz.json:");
    return 0;
  }
  // Written and read back: an equal DOM. Written again: the same text from then on. (Not
  // necessarily from the first writing: -0.0 is written "-0", which reads back as the exact
  // integer 0 -- equal as a number -- and is then written "0".)
  const std::string once = written(doc);
  const JsonValue again = reparse(once);
  if (!(again == doc)) erm::fuzz::fail("write_json's text parses to another DOM", once);
  const std::string twice = written(again);
  const JsonValue third = reparse(twice);
  if (!(third == again)) erm::fuzz::fail("write_json's text parses to another DOM", twice);
  if (const std::string thrice = written(third); thrice != twice)
    erm::fuzz::fail("writing is not a fixpoint", twice + "\n-- written again --\n" + thrice);
  walk(JsonField(doc, "fuzz.json"), 64);
  return 0;
}
