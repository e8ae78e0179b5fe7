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
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 32.9, "ule_detector": 55.7}, "B": {"ule": 0.5, "ule_detector": 1}}})");
  CHECK(read_thresholds(kPath) == std::map<char, double>{{'A', 32.9}, {'B', 0.5}});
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
  // 0 would read "detector.ule: not set" later, naming neither the file nor the field.
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 30}, "B": {"ule": 0}}})");
  CHECK(error_of([] { read_thresholds(kPath); }) == kPath + ": locations.B.ule: must be > 0 (0 leaves detector.ule unset), got 0");
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 30}}})");
  CHECK(error_of([] { read_threshold(kPath, 'C'); }) == kPath + ": locations: no location 'C' (the scenario's), key 'ule'");
  std::remove(kPath.c_str());
}

TEST_CASE("thresholds: the product default's ULe is read only for the detector it was calibrated for") {
  const std::string block =
      R"("product_detector": {"signal": "corridor", "rule": "persistence", "window_size": 15, "median_window": 1, "persistence_count": 3, "persistence_window": 3})";
  write(R"({"format": "erm-thresholds/1", )" + block + R"(, "locations": {"A": {"ule": 30, "ule_product": 1.4}}})");
  CHECK(read_threshold(kPath, 'A', erm::sim::kProductUleKey) == 1.4);
  CHECK(read_threshold(kPath, 'A') == 30.0);
  std::string other = block;
  other.replace(other.find("\"persistence_count\": 3"), 22, "\"persistence_count\": 4");
  write(R"({"format": "erm-thresholds/1", )" + other + R"(, "locations": {"A": {"ule": 30, "ule_product": 1.4}}})");
  CHECK(error_of([] { read_threshold(kPath, 'A', erm::sim::kProductUleKey); }) ==
        kPath + ": product_detector.persistence_count: calibrated for 4, the product default has 3: re-calibrate");
  CHECK(read_threshold(kPath, 'A') == 30.0);  // the paper's key needs no block
  write(R"({"format": "erm-thresholds/1", "locations": {"A": {"ule": 30, "ule_product": 1.4}}})");
  CHECK(error_of([] { read_threshold(kPath, 'A', erm::sim::kProductUleKey); }) == kPath + ": missing field 'product_detector'");
  std::remove(kPath.c_str());
}

TEST_CASE("thresholds: the key of a detector: ule for the paper's rule, ule_product for the product's, none for others") {
  erm::executive::SupervisorConfig c;
  CHECK(erm::sim::ule_key_for(c) == "ule");
  erm::executive::apply_preset(c, erm::executive::DetectorPreset::product);
  CHECK(erm::sim::ule_key_for(c) == "ule_product");
  c.detector.median_window = 5;
  CHECK(erm::sim::ule_key_for(c).empty());
}
