#include "runtime/host/cli/json_value.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <unordered_set>

#include "runtime/host/cli/input_file.hpp"
#include "runtime/host/cli/message_text.hpp"

namespace erm::cli {

// --- the DOM -------------------------------------------------------------------------------

// Exact integers compare exactly (2^53 + 1 differs from 2^53); otherwise by value, so 1.0 read
// from "1.0" equals 1 written back as "1".
bool operator==(const JsonValue::Number& a, const JsonValue::Number& b) {
  if (a.exact_integer && b.exact_integer) return a.integer == b.integer;
  return a.value == b.value;
}

bool operator==(const JsonValue& a, const JsonValue& b) { return a.data_ == b.data_; }

JsonValue JsonValue::make_bool(bool v) {
  JsonValue j;
  j.data_ = v;
  return j;
}

JsonValue JsonValue::make_number(double v) { return make_number(Number{v, false, 0}); }

JsonValue JsonValue::make_integer(std::int64_t v) {
  return make_number(Number{static_cast<double>(v), true, v});
}

JsonValue JsonValue::make_number(Number v) {
  JsonValue j;
  j.data_ = v;
  return j;
}

JsonValue JsonValue::make_string(std::string v) {
  JsonValue j;
  j.data_ = std::move(v);
  return j;
}

JsonValue JsonValue::make_array(Array v) {
  JsonValue j;
  j.data_ = std::move(v);
  return j;
}

JsonValue JsonValue::make_object(Object v) {
  JsonValue j;
  j.data_ = std::move(v);
  return j;
}

namespace {

template <class T>
const T& get_checked(const auto& data, JsonValue::Kind wanted, JsonValue::Kind actual) {
  if (const T* p = std::get_if<T>(&data)) return *p;
  throw std::logic_error(std::string("JsonValue: expected ") + kind_name(wanted) + ", is " + kind_name(actual));
}

}  // namespace

bool JsonValue::boolean() const { return get_checked<bool>(data_, Kind::boolean, kind()); }
const JsonValue::Number& JsonValue::number() const { return get_checked<Number>(data_, Kind::number, kind()); }
const std::string& JsonValue::string() const { return get_checked<std::string>(data_, Kind::string, kind()); }
const JsonValue::Array& JsonValue::array() const { return get_checked<Array>(data_, Kind::array, kind()); }
const JsonValue::Object& JsonValue::object() const { return get_checked<Object>(data_, Kind::object, kind()); }

const JsonValue* JsonValue::find(std::string_view key) const {
  for (const auto& [name, value] : object()) {
    if (name == key) return &value;
  }
  return nullptr;
}

const char* kind_name(JsonValue::Kind kind) {
  switch (kind) {
    case JsonValue::Kind::null: return "null";
    case JsonValue::Kind::boolean: return "a boolean";
    case JsonValue::Kind::number: return "a number";
    case JsonValue::Kind::string: return "a string";
    case JsonValue::Kind::array: return "an array";
    case JsonValue::Kind::object: return "an object";
  }
  return "?";
}

// --- the parser ----------------------------------------------------------------------------

namespace {

constexpr int kMaxDepth = 256;

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  JsonValue document() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a byte-order mark some editors add
    skip_whitespace();
    JsonValue root = value(0);
    skip_whitespace();
    if (pos_ != text_.size()) fail(pos_, "unexpected text after the JSON value");
    return root;
  }

 private:
  // Line and column are only needed for an error, so they are counted then.
  [[noreturn]] void fail(std::size_t at, const std::string& message) const {
    std::size_t line = 1;
    std::size_t column = 1;
    for (std::size_t i = 0; i < at && i < text_.size(); ++i) {
      const auto c = static_cast<unsigned char>(text_[i]);
      if (c == '\n') {
        ++line;
        column = 1;
      } else if ((c & 0xC0) != 0x80) {  // UTF-8 continuation bytes are not columns
        ++column;
      }
    }
    throw InputError(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message);
  }

  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return at_end() ? '\0' : text_[pos_]; }

  void skip_whitespace() {
    while (!at_end() && (peek() == ' ' || peek() == '\t' || peek() == '\n' || peek() == '\r')) ++pos_;
  }

  JsonValue value(int depth) {
    switch (peek()) {
      case '{': return object(depth + 1);
      case '[': return array(depth + 1);
      case '"': return JsonValue::make_string(string());
      case 't': return literal("true", JsonValue::make_bool(true));
      case 'f': return literal("false", JsonValue::make_bool(false));
      case 'n': return literal("null", JsonValue());
      default:
        if (peek() == '-' || (peek() >= '0' && peek() <= '9')) return number();
        fail(pos_, "expected a value");
    }
  }

  JsonValue literal(std::string_view word, JsonValue result) {
    if (text_.substr(pos_, word.size()) != word) fail(pos_, "invalid literal (expected true, false or null)");
    pos_ += word.size();
    return result;
  }

  void enter(int depth) const {
    if (depth > kMaxDepth) fail(pos_, "nesting deeper than " + std::to_string(kMaxDepth) + " levels");
  }

  JsonValue object(int depth) {
    enter(depth);
    ++pos_;  // '{'
    JsonValue::Object members;
    std::unordered_set<std::string> seen;
    skip_whitespace();
    if (peek() == '}') {
      ++pos_;
      return JsonValue::make_object(std::move(members));
    }
    while (true) {
      if (peek() != '"') fail(pos_, members.empty() ? "expected a string key or '}'" : "expected a string key");
      const std::size_t key_pos = pos_;
      std::string key = string();
      if (!seen.insert(key).second) fail(key_pos, "duplicate key " + quote(key));
      skip_whitespace();
      if (peek() != ':') fail(pos_, "expected ':' after object key");
      ++pos_;
      skip_whitespace();
      JsonValue member = value(depth);
      members.emplace_back(std::move(key), std::move(member));
      skip_whitespace();
      if (peek() == '}') {
        ++pos_;
        return JsonValue::make_object(std::move(members));
      }
      if (peek() != ',') fail(pos_, "expected ',' or '}' after object member");
      ++pos_;
      skip_whitespace();
      if (peek() == '}') fail(pos_, "trailing comma before '}'");
    }
  }

  JsonValue array(int depth) {
    enter(depth);
    ++pos_;  // '['
    JsonValue::Array elements;
    skip_whitespace();
    if (peek() == ']') {
      ++pos_;
      return JsonValue::make_array(std::move(elements));
    }
    while (true) {
      elements.push_back(value(depth));
      skip_whitespace();
      if (peek() == ']') {
        ++pos_;
        return JsonValue::make_array(std::move(elements));
      }
      if (peek() != ',') fail(pos_, "expected ',' or ']' after array element");
      ++pos_;
      skip_whitespace();
      if (peek() == ']') fail(pos_, "trailing comma before ']'");
    }
  }

  bool digit() const { return peek() >= '0' && peek() <= '9'; }

  // Checks the RFC grammar by hand (from_chars alone would accept "01" or "1." variants), then
  // converts the whole literal.
  JsonValue number() {
    const std::size_t start = pos_;
    if (peek() == '-') ++pos_;
    if (!digit()) fail(pos_, "expected a digit after '-'");
    if (peek() == '0') {
      ++pos_;
      if (digit()) fail(pos_ - 1, "leading zeros are not allowed");
    } else {
      while (digit()) ++pos_;
    }
    bool integral = true;
    if (peek() == '.') {
      integral = false;
      ++pos_;
      if (!digit()) fail(pos_, "expected a digit after '.'");
      while (digit()) ++pos_;
    }
    if (peek() == 'e' || peek() == 'E') {
      integral = false;
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      if (!digit()) fail(pos_, "expected a digit in the exponent");
      while (digit()) ++pos_;
    }
    const std::string_view literal = text_.substr(start, pos_ - start);
    JsonValue::Number n;
    if (integral) {
      const auto [end, ec] = std::from_chars(literal.data(), literal.data() + literal.size(), n.integer);
      n.exact_integer = ec == std::errc{};
    }
    const auto [end, ec] = std::from_chars(literal.data(), literal.data() + literal.size(), n.value);
    if (ec == std::errc::result_out_of_range) {
      // Underflow is fine (strtod gives the nearest subnormal or zero); overflow to infinity is not.
      n.value = std::strtod(std::string(literal).c_str(), nullptr);
      if (std::isinf(n.value)) fail(start, "number out of range: " + std::string(literal));
    }
    return JsonValue::make_number(n);
  }

  static int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  // Reads the four hex digits after "\u" (pos_ at the backslash).
  std::uint32_t unicode_escape() {
    const std::size_t escape_pos = pos_;
    pos_ += 2;
    std::uint32_t code = 0;
    for (int i = 0; i < 4; ++i) {
      const int h = hex_value(peek());
      if (h < 0) fail(escape_pos, "expected 4 hex digits after \\u");
      code = code * 16 + static_cast<std::uint32_t>(h);
      ++pos_;
    }
    return code;
  }

  static void append_utf8(std::string& out, std::uint32_t code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (code >> 18));
      out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  // Length of the well-formed UTF-8 sequence at pos_ (no overlongs, surrogates or code points
  // above U+10FFFF), or 0.
  std::size_t utf8_sequence() const {
    const auto byte = [&](std::size_t i) {
      return pos_ + i < text_.size() ? static_cast<unsigned char>(text_[pos_ + i]) : 0u;
    };
    const unsigned b0 = byte(0);
    std::size_t length = 0;
    unsigned low = 0x80;  // allowed range of the second byte
    unsigned high = 0xBF;
    if (b0 >= 0xC2 && b0 <= 0xDF) {
      length = 2;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
      length = 3;
      if (b0 == 0xE0) low = 0xA0;   // overlong
      if (b0 == 0xED) high = 0x9F;  // surrogates
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
      length = 4;
      if (b0 == 0xF0) low = 0x90;   // overlong
      if (b0 == 0xF4) high = 0x8F;  // above U+10FFFF
    } else {
      return 0;
    }
    if (byte(1) < low || byte(1) > high) return 0;
    for (std::size_t i = 2; i < length; ++i) {
      if (byte(i) < 0x80 || byte(i) > 0xBF) return 0;
    }
    return length;
  }

  std::string string() {
    const std::size_t open = pos_;
    ++pos_;  // '"'
    std::string out;
    while (true) {
      if (at_end()) fail(open, "unterminated string");
      const auto c = static_cast<unsigned char>(peek());
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (c < 0x20) fail(pos_, "unescaped control character in string");
      if (c >= 0x80) {
        const std::size_t length = utf8_sequence();
        if (length == 0) fail(pos_, "invalid UTF-8 in string");
        out.append(text_.substr(pos_, length));
        pos_ += length;
        continue;
      }
      if (c != '\\') {
        out += static_cast<char>(c);
        ++pos_;
        continue;
      }
      escape(out);
    }
  }

  void escape(std::string& out) {
    const std::size_t escape_pos = pos_;
    const char e = pos_ + 1 < text_.size() ? text_[pos_ + 1] : '\0';
    const char* simple = nullptr;
    switch (e) {
      case '"': simple = "\""; break;
      case '\\': simple = "\\"; break;
      case '/': simple = "/"; break;
      case 'b': simple = "\b"; break;
      case 'f': simple = "\f"; break;
      case 'n': simple = "\n"; break;
      case 'r': simple = "\r"; break;
      case 't': simple = "\t"; break;
      case 'u': break;
      default: fail(escape_pos, "invalid escape in string");
    }
    if (simple) {
      out += simple;
      pos_ += 2;
      return;
    }
    std::uint32_t code = unicode_escape();
    if (code >= 0xDC00 && code <= 0xDFFF) fail(escape_pos, "unpaired low surrogate in \\u escape");
    if (code >= 0xD800 && code <= 0xDBFF) {
      if (text_.substr(pos_, 2) != "\\u") fail(escape_pos, "high surrogate not followed by a low surrogate");
      const std::size_t low_pos = pos_;
      const std::uint32_t low = unicode_escape();
      if (low < 0xDC00 || low > 0xDFFF) fail(low_pos, "high surrogate not followed by a low surrogate");
      code = 0x10000 + ((code - 0xD800) << 10) + (low - 0xDC00);
    }
    append_utf8(out, code);
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

JsonValue parse_json(std::string_view text, const std::string& source_name) {
  return Parser(text, source_name).document();
}

JsonValue read_json_file(const std::string& path) {
  return parse_json(read_file_text(path, kMaxJsonFileBytes, "a JSON file"), path);
}

void write_json(JsonWriter& out, const JsonValue& value) {
  switch (value.kind()) {
    case JsonValue::Kind::null: out.null(); break;
    case JsonValue::Kind::boolean: out.value(value.boolean()); break;
    case JsonValue::Kind::number: {
      const auto& n = value.number();
      if (n.exact_integer) out.value(n.integer);
      else out.value(n.value);
      break;
    }
    case JsonValue::Kind::string: out.value(value.string()); break;
    case JsonValue::Kind::array:
      out.begin_array();
      for (const auto& element : value.array()) write_json(out, element);
      out.end_array();
      break;
    case JsonValue::Kind::object:
      out.begin_object();
      for (const auto& [key, member] : value.object()) {
        out.key(key);
        write_json(out, member);
      }
      out.end_object();
      break;
  }
}

// --- checked access ------------------------------------------------------------------------

namespace {

using base::format_number;

// How a value reads in a message: numbers by value, the rest by kind.
std::string describe(const JsonValue& v) {
  if (v.kind() != JsonValue::Kind::number) return kind_name(v.kind());
  const auto& n = v.number();
  return n.exact_integer ? std::to_string(n.integer) : format_number(n.value);
}

}  // namespace

JsonField::JsonField(const JsonValue& value, std::string source, std::string path)
    : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

void JsonField::fail(const std::string& problem) const {
  throw InputError(source_ + ": " + (path_.empty() ? "" : path_ + ": ") + problem);
}

void JsonField::expect(JsonValue::Kind kind) const {
  if (value_->kind() != kind) {
    fail(std::string("expected ") + kind_name(kind) + ", got " + kind_name(value_->kind()));
  }
}

JsonField JsonField::child(const JsonValue& value, std::string path) const {
  return JsonField(value, source_, std::move(path));
}

JsonField JsonField::at(std::string_view key) const {
  if (auto member = find(key)) return *member;
  fail("missing field " + quote(key));
}

std::optional<JsonField> JsonField::find(std::string_view key) const {
  expect(JsonValue::Kind::object);
  const JsonValue* member = value_->find(key);
  if (!member) return std::nullopt;
  return child(*member, path_.empty() ? printable(key) : path_ + "." + printable(key));
}

bool JsonField::has(std::string_view key) const { return find(key).has_value(); }

std::vector<std::pair<std::string, JsonField>> JsonField::members() const {
  expect(JsonValue::Kind::object);
  std::vector<std::pair<std::string, JsonField>> out;
  for (const auto& [key, member] : value_->object()) {
    out.emplace_back(key, child(member, path_.empty() ? printable(key) : path_ + "." + printable(key)));
  }
  return out;
}

void JsonField::allow_only(std::initializer_list<std::string_view> keys) const {
  expect(JsonValue::Kind::object);
  for (const auto& member : value_->object()) {
    bool known = false;
    for (const auto key : keys) known = known || member.first == key;
    if (!known) fail("unknown field " + quote(member.first));
  }
}

std::size_t JsonField::size() const {
  expect(JsonValue::Kind::array);
  return value_->array().size();
}

const JsonField& JsonField::expect_size(std::size_t n) const {
  if (size() != n) fail("expected " + std::to_string(n) + " elements, got " + std::to_string(size()));
  return *this;
}

JsonField JsonField::index(std::size_t i) const {
  if (i >= size()) fail("no element [" + std::to_string(i) + "] (the array has " + std::to_string(size()) + ")");
  return child(value_->array()[i], path_ + "[" + std::to_string(i) + "]");
}

std::vector<JsonField> JsonField::elements() const {
  std::vector<JsonField> out;
  for (std::size_t i = 0; i < size(); ++i) out.push_back(index(i));
  return out;
}

bool JsonField::as_bool() const {
  expect(JsonValue::Kind::boolean);
  return value_->boolean();
}

const std::string& JsonField::as_string() const {
  expect(JsonValue::Kind::string);
  return value_->string();
}

double JsonField::as_number() const {
  expect(JsonValue::Kind::number);
  return value_->number().value;
}

std::int64_t JsonField::as_integer() const {
  expect(JsonValue::Kind::number);
  const auto& n = value_->number();
  if (n.exact_integer) return n.integer;
  constexpr double kExact = 9007199254740992.0;  // 2^53
  if (n.value != std::floor(n.value) || std::fabs(n.value) > kExact) {
    fail("expected an integer, got " + describe(*value_));
  }
  return static_cast<std::int64_t>(n.value);
}

double JsonField::number_in(double min, double max) const {
  const double v = as_number();
  if (!(v >= min && v <= max)) {
    fail("must be in [" + format_number(min) + ", " + format_number(max) + "], got " + describe(*value_));
  }
  return v;
}

std::int64_t JsonField::integer_in(std::int64_t min, std::int64_t max) const {
  const std::int64_t v = as_integer();
  if (v < min || v > max) {
    fail("must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + describe(*value_));
  }
  return v;
}

}  // namespace erm::cli
