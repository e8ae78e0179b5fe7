#pragma once
// A small streaming JSON writer for the tools' --json output: commas, quoting and escaping are
// its job, so callers only say what goes where. Doubles print in the shortest form that reads
// back exactly; NaN and Inf, which JSON cannot carry, print as null.

#include <cstdint>
#include <ostream>
#include <string_view>
#include <vector>

namespace erm::cli {

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& out) : out_(out) {}
  ~JsonWriter();  // ends with a newline once the top-level value is complete

  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  JsonWriter& key(std::string_view name);

  JsonWriter& value(double v);
  JsonWriter& value(std::int64_t v);
  JsonWriter& value(std::uint64_t v);
  JsonWriter& value(int v) { return value(static_cast<std::int64_t>(v)); }
  JsonWriter& value(bool v);
  JsonWriter& value(std::string_view v);
  JsonWriter& value(const char* v) { return value(std::string_view(v)); }
  JsonWriter& null();

  template <class T>
  JsonWriter& field(std::string_view name, const T& v) {
    key(name);
    return value(v);
  }

 private:
  JsonWriter& close();
  void before_value();
  void newline();
  void write_string(std::string_view v);

  std::ostream& out_;
  struct Level {
    bool array;
    bool empty = true;
  };
  std::vector<Level> stack_;
  bool after_key_ = false;
};

}  // namespace erm::cli
