#include "tests/bench/report.hpp"

#include <iomanip>
#include <iostream>

#include "runtime/host/cli/json_writer.hpp"

namespace erm::bench {

void Report::add_timing(const std::string& prefix, const cli::Summary& s, const std::string& note) {
  add(prefix + "_p50", s.median, note + " (median)");
  add(prefix + "_p99", s.p99, note + " (99th percentile)");
  add(prefix + "_max", s.max, note + " (max)");
  add(prefix + "_min", s.min, note + " (min)");
  add(prefix + "_mean", s.mean, note + " (mean)");
}

void Report::add(const std::string& name, double value, const std::string& note) {
  figures_.push_back({name, value, note});
}

void Report::add_table(const std::string& name, std::vector<std::string> columns,
                       std::vector<std::vector<double>> rows) {
  tables_.push_back({name, std::move(columns), std::move(rows)});
}

void Report::print(bool json) const {
  if (json) {
    cli::JsonWriter out(std::cout);
    out.begin_object().field("bench", bench_);
    for (const auto& f : figures_) out.field(f.name, f.value);
    for (const auto& t : tables_) {
      out.key(t.name).begin_array();
      for (const auto& row : t.rows) {
        out.begin_object();
        for (std::size_t c = 0; c < t.columns.size(); ++c) out.field(t.columns[c], row[c]);
        out.end_object();
      }
      out.end_array();
    }
    out.end_object();
    return;
  }
  std::cout << "erm-bench " << bench_ << "\n";
  for (const auto& t : tables_) {
    std::cout << "  " << t.name << ":\n   ";
    for (const auto& c : t.columns) std::cout << std::setw(12) << c;
    std::cout << "\n";
    for (const auto& row : t.rows) {
      std::cout << "   ";
      for (const double v : row) std::cout << std::setw(12) << std::setprecision(4) << v;
      std::cout << "\n";
    }
  }
  for (const auto& f : figures_) {
    std::cout << "  " << std::left << std::setw(28) << f.name << std::right << std::setw(14)
              << std::setprecision(5) << f.value << "  " << f.note << "\n";
  }
}

}  // namespace erm::bench
