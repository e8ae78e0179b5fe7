#include "runtime/host/cli/progress_bar.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

namespace erm::cli {

ProgressBar::ProgressBar(std::string label, std::uint64_t total)
    : label_(std::move(label)),
      total_(total == 0 ? 1 : total),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)),
      terminal_(isatty(STDERR_FILENO) != 0) {}

double ProgressBar::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::update(std::uint64_t done, const std::string& detail) {
  if (terminal_) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    draw(done, detail);
    return;
  }
  const int tenth = static_cast<int>(10 * std::min(done, total_) / total_);
  if (tenth == last_tenth_) return;
  last_tenth_ = tenth;
  draw(done, detail);
}

void ProgressBar::finish(const std::string& detail) {
  draw(total_, detail);
  if (terminal_) std::cerr << '\n';
  std::cerr << std::flush;
}

void ProgressBar::draw(std::uint64_t done, const std::string& detail) {
  constexpr int kWidth = 20;
  const double fraction = static_cast<double>(std::min(done, total_)) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kWidth);
  std::ostringstream line;
  line << label_ << " [" << std::string(static_cast<std::size_t>(filled), '#')
       << std::string(static_cast<std::size_t>(kWidth - filled), '.') << "] " << static_cast<int>(100 * fraction)
       << "%  " << done << "/" << total_;
  if (!detail.empty()) line << "  " << detail;
  const double elapsed = elapsed_s();
  if (done >= total_) {
    line << "  took " << format_duration(elapsed);
  } else if (done > 0) {
    line << "  ETA " << format_duration(elapsed * static_cast<double>(total_ - done) / static_cast<double>(done));
  }
  // Pad so a shorter line fully overwrites a longer one.
  std::cerr << (terminal_ ? "\r" : "") << line.str() << (terminal_ ? "    " : "\n") << std::flush;
}

std::string format_duration(double seconds) {
  const auto s = static_cast<long>(std::lround(std::max(0.0, seconds)));
  char text[32];
  if (s < 60)
    std::snprintf(text, sizeof text, "%ld s", s);
  else if (s < 3600)
    std::snprintf(text, sizeof text, "%ld min %02ld s", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld h %02ld min", s / 3600, (s / 60) % 60);
  return text;
}

}  // namespace erm::cli
