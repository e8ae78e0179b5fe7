// The thresholds file (sim/experiment/thresholds.hpp): its format is checked, every ULe must lie
// in detector.ule's range, and a location the scenario needs but the file lacks is an error
// naming the file, not std::map::at's "map::at".

#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include "runtime/host/cli/number_file.hpp"
#include "sim/experiment/thresholds.hpp"

using erm::sim::read_threshold;
using erm::sim::read_thresholds;

namespace {

const std::string kPath = "erm_test_thresholds.json";

void write(const std::string& text) { std::ofstream(kPath) << text; }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const erm::cli::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("thresholds: a well-formed file reads per location") {
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 32.9, "ule_detector": 55.7}, "B": {"ule": 0, "ule_detector": 1}}})");
  CHECK(read_thresholds(kPath) == std::map<char, double>{{'A', 32.9}, {'B', 0.0}});
  CHECK(read_threshold(kPath, 'A', "ule_detector") == 55.7);
  std::remove(kPath.c_str());
}

TEST_CASE("thresholds: format, range and missing locations are one-line errors naming the file") {
  write(R"({"locations": {"A": {"ule": 32.9}}})");
  CHECK(error_of([] { read_thresholds(kPath); }) == kPath + ": missing field 'format'");
  write(R"({"format": "erm-thresholds/2", "locations": {"A": {"ule": 32.9}}})");
  CHECK(error_of([] { read_thresholds(kPath); }) == kPath + ": format: expected 'erm-thresholds/1', got 'erm-thresholds/2'");
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 20000}}})");
  CHECK(error_of([] { read_thresholds(kPath); }) == kPath + ": locations.A.ule: must be in [0, 12288], got 20000");
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": -1}}})");
  CHECK(error_of([] { read_thresholds(kPath); }) == kPath + ": locations.A.ule: must be in [0, 12288], got -1");
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 30}}})");
  CHECK(error_of([] { read_threshold(kPath, 'C'); }) == kPath + ": locations: no location 'C' (the scenario's), key 'ule'");
  std::remove(kPath.c_str());
}
