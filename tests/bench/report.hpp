#pragma once
// How every erm-bench subcommand reports: a table for people, or JSON with --json. Figures
// are named <what>_<unit>_<statistic>, e.g. step_us_p50.

#include <string>
#include <vector>

#include "runtime/host/cli/summary_stats.hpp"

namespace erm::bench {

struct Figure {
  std::string name;  // JSON key, e.g. "step_us_p50"
  double value;
  std::string note;  // shown in the table only
};

class Report {
 public:
  explicit Report(std::string bench) : bench_(std::move(bench)) {}

  // Adds <prefix>_p50, <prefix>_p99, <prefix>_max (and _min, _mean) of a timing sample.
  void add_timing(const std::string& prefix, const cli::Summary& summary, const std::string& note);
  void add(const std::string& name, double value, const std::string& note = "");
  // A table of rows with named columns: a JSON array of objects, or an aligned text table.
  void add_table(const std::string& name, std::vector<std::string> columns,
                 std::vector<std::vector<double>> rows);

  void print(bool json) const;

 private:
  std::string bench_;
  std::vector<Figure> figures_;
  struct Table {
    std::string name;
    std::vector<std::string> columns;
    std::vector<std::vector<double>> rows;
  };
  std::vector<Table> tables_;
};

}  // namespace erm::bench
