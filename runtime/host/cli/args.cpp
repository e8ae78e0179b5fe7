#include "runtime/host/cli/args.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <sstream>

#include "runtime/host/cli/message_text.hpp"

namespace erm::cli {

std::vector<std::string> split_list(const std::string& text, char separator) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, separator);)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::optional<double> parse_double(const std::string& text) {
  double value = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc{} || end != last || first == last || !std::isfinite(value)) return std::nullopt;
  return value;
}

Args::Args(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  flag("help", "show this help and exit");
}

Args& Args::option(const std::string& name, const std::string& metavar, const std::string& help,
                   std::optional<std::string> fallback) {
  order_.push_back(name);
  specs_[name] = Spec{metavar, help, std::move(fallback), false};
  return *this;
}

Args& Args::required(const std::string& name, const std::string& metavar, const std::string& help) {
  option(name, metavar, help);
  specs_[name].required = true;
  return *this;
}

Args& Args::flag(const std::string& name, const std::string& help) {
  order_.push_back(name);
  specs_[name] = Spec{"", help, std::nullopt, false};
  return *this;
}

bool Args::parse(int argc, const char* const* argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument " + quote(arg) + " (see --help)");
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const auto it = specs_.find(name);
    if (it == specs_.end()) throw UsageError("unknown option --" + echo(name) + " (see --help)");
    if (values_.count(name) != 0 && !it->second.repeatable) throw UsageError("--" + name + ": given twice");
    if (it->second.metavar.empty()) {
      if (inline_value) throw UsageError("--" + name + " takes no value");
      values_.insert_or_assign(name, std::string("1"));  // a flag has no value; "1" marks it given
    } else if (inline_value) {
      values_[name] = *inline_value;
    } else {
      if (i + 1 >= argc) throw UsageError("--" + name + " needs a value " + it->second.metavar);
      values_[name] = argv[++i];
    }
    all_values_[name].push_back(values_[name]);
  }
  if (given("help")) {
    std::cout << usage();
    return false;
  }
  for (const auto& name : order_) {
    if (specs_.at(name).required && !given(name)) throw UsageError("missing --" + name + " (see --help)");
  }
  return true;
}

const Args::Spec& Args::spec(const std::string& name) const {
  const auto it = specs_.find(name);
  if (it == specs_.end()) throw std::logic_error("option --" + name + " was never declared");
  return it->second;
}

Args& Args::repeatable(const std::string& name) {
  specs_.at(name).repeatable = true;
  return *this;
}

std::vector<std::string> Args::get_all(const std::string& name) const {
  (void)spec(name);
  const auto it = all_values_.find(name);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

bool Args::given(const std::string& name) const {
  (void)spec(name);
  return values_.count(name) != 0;
}

bool Args::has(const std::string& name) const { return given(name) || spec(name).fallback.has_value(); }

std::string Args::get(const std::string& name) const {
  if (const auto it = values_.find(name); it != values_.end()) return it->second;
  if (const auto& fallback = spec(name).fallback) return *fallback;
  throw UsageError("missing --" + name);
}

double Args::get_double(const std::string& name) const {
  const std::string text = get(name);
  const auto value = parse_double(text);
  if (!value) throw UsageError("--" + name + ": expected a number, got " + quote(text));
  return *value;
}

long Args::get_int(const std::string& name, long min, long max) const {
  const std::string text = get(name);
  long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || value < min || value > max) {
    throw UsageError("--" + name + ": expected an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got " + quote(text));
  }
  return value;
}

std::string Args::usage() const {
  std::ostringstream out;
  out << "usage: " << program_ << " [options]\n\n"
      << summary_ << "\n\noptions:\n";
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    std::string left = "  --" + name + (s.metavar.empty() ? "" : " " + s.metavar);
    constexpr std::size_t kHelpColumn = 28;
    if (left.size() < kHelpColumn) left.resize(kHelpColumn, ' ');
    else left += "\n" + std::string(kHelpColumn, ' ');
    std::string help = s.help;  // a multi-line help continues in the help column
    for (auto at = help.find('\n'); at != std::string::npos; at = help.find('\n', at + 1 + kHelpColumn))
      help.insert(at + 1, kHelpColumn, ' ');
    out << left << help;
    if (s.required) out << " (required)";
    if (s.fallback) out << " (default " << *s.fallback << ")";
    out << "\n";
  }
  return out.str();
}

}  // namespace erm::cli
