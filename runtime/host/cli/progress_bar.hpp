#pragma once
// A one-line progress bar on stderr for the host tools' long jobs:
//   train epoch 3/10 [##########..........]  50%  1,600/3,200  loss 412.7  ETA 1 min 05 s
// Redrawn at most ten times a second (and at the end), so it costs nothing per item. Written
// with '\r' on a terminal; when stderr is not a terminal (CI logs) one line per tenth instead.

#include <chrono>
#include <cstdint>
#include <string>

namespace erm::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::uint64_t total);

  // `done` items of `total`; `detail` is appended (e.g. "loss 412.7").
  void update(std::uint64_t done, const std::string& detail = {});
  // Draws 100% and ends the line.
  void finish(const std::string& detail = {});

  double elapsed_s() const;

 private:
  void draw(std::uint64_t done, const std::string& detail);

  std::string label_;
  std::uint64_t total_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool terminal_;
  int last_tenth_ = -1;
};

// "1 min 05 s", "42 s", "2 h 03 min".
std::string format_duration(double seconds);

}  // namespace erm::cli
