#pragma once
// A small JSON reader for the host tools' inputs (scenario files, model cards, safetensors
// headers): a strict RFC 8259 parser into a DOM, and JsonField, a checked view of a DOM node
// that knows its file and path, so validation errors are one line naming both, e.g.
// "scenario_1.json: obstacle.size[1]: must be in [0.1, 20], got 35".
// Host-side only: allocates and throws.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::cli {

class JsonValue {
 public:
  enum class Kind { null,
                    boolean,
                    number,
                    string,
                    array,
                    object };
  using Array = std::vector<JsonValue>;
  using Member = std::pair<std::string, JsonValue>;
  using Object = std::vector<Member>;  // in document order; keys are unique

  // A number keeps its double and, when the literal was an integer that fits, the exact int64:
  // safetensors offsets beyond 2^53 would not survive a double.
  struct Number {
    double value = 0.0;
    bool exact_integer = false;
    std::int64_t integer = 0;  // valid when exact_integer
    friend bool operator==(const Number& a, const Number& b);
  };

  JsonValue() = default;  // null
  static JsonValue make_bool(bool v);
  static JsonValue make_number(double v);
  static JsonValue make_integer(std::int64_t v);
  static JsonValue make_string(std::string v);
  static JsonValue make_array(Array v);
  static JsonValue make_object(Object v);
  static JsonValue make_number(Number v);

  Kind kind() const { return static_cast<Kind>(data_.index()); }
  bool is_null() const { return kind() == Kind::null; }

  // Unchecked access: a wrong kind is a programming error (std::logic_error). Input validation
  // goes through JsonField, whose errors name the file and field.
  bool boolean() const;
  const Number& number() const;
  const std::string& string() const;
  const Array& array() const;
  const Object& object() const;
  const JsonValue* find(std::string_view key) const;  // object member or nullptr; linear

  friend bool operator==(const JsonValue& a, const JsonValue& b);

 private:
  // The alternatives' order is Kind's.
  std::variant<std::monostate, bool, Number, std::string, Array, Object> data_;
};

// "null", "a boolean", "a number", "a string", "an array", "an object": for messages.
const char* kind_name(JsonValue::Kind kind);

// Strict RFC 8259: no comments, trailing commas, leading zeros, unescaped control characters,
// invalid UTF-8, lone surrogates, duplicate keys or numbers beyond the double range; nesting
// at most 256 deep. A leading UTF-8 byte-order mark is skipped. Errors throw InputError
// "source:line:column: message" (column counts code points from 1).
JsonValue parse_json(std::string_view text, const std::string& source_name);

// Reads and parses a file; the path is the source name in messages. The file is checked first
// (input_file.hpp): a directory or device is refused, and so is one over kMaxJsonFileBytes.
JsonValue read_json_file(const std::string& path);

// Writes the DOM (integers as integers, so exact ones stay exact).
void write_json(JsonWriter& out, const JsonValue& value);

// A checked view of one node of a document: its accessors throw InputError
// "source: path: problem" (path omitted at the root). It refers to the DOM, which must outlive it.
class JsonField {
 public:
  JsonField(const JsonValue& value, std::string source, std::string path = "");

  const JsonValue& value() const { return *value_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(const std::string& problem) const;  // for checks of the caller's own

  // Objects.
  JsonField at(std::string_view key) const;                   // required member: "missing field 'key'"
  std::optional<JsonField> find(std::string_view key) const;  // optional member
  bool has(std::string_view key) const;
  std::vector<std::pair<std::string, JsonField>> members() const;
  void allow_only(std::initializer_list<std::string_view> keys) const;  // "unknown field 'k'"

  // Arrays.
  std::size_t size() const;
  const JsonField& expect_size(std::size_t n) const;  // "expected 3 elements, got 2"
  JsonField index(std::size_t i) const;
  std::vector<JsonField> elements() const;

  // Scalars.
  bool is_null() const { return value_->is_null(); }
  bool as_bool() const;
  const std::string& as_string() const;
  double as_number() const;
  // Exact integers only: an integer literal that fits int64, or a number such as 1e3 whose
  // double is integral and within ±2^53 (where doubles are exact).
  std::int64_t as_integer() const;
  double number_in(double min, double max) const;                     // inclusive
  std::int64_t integer_in(std::int64_t min, std::int64_t max) const;  // inclusive

 private:
  void expect(JsonValue::Kind kind) const;
  JsonField child(const JsonValue& value, std::string path) const;

  const JsonValue* value_;
  std::string source_;
  std::string path_;
};

}  // namespace erm::cli
