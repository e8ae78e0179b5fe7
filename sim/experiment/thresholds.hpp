#pragma once
// The detection thresholds file (runtime/models/vae.thresholds.json, toolchain/ship-model.sh):
//   {"format": "erm-thresholds/1", ..., "locations": {"A": {"ule": 248.6, "ule_detector": 427.1, ...}, ...}}
// ULe per location letter, on e_t (summed squared error on [0, 1]), under one of several keys:
//   ule           the paper's recipe: the rho = 0.995 quantile of a Burr III fit to nominal e_t
//   ule_detector  the lowest ULe at which the detector did not fire on any nominal run (its
//                 statistic's maximum there, + 5 %): a threshold for the detector, not for e_t
//   ule_product   the product default's (executive::DetectorPreset::product), calibrated to a
//                 false-alarm rate per hour by erm-sim detector-study; the file's
//                 "product_detector" block says which detector it was calibrated for, and a
//                 file whose block differs from the code's preset is refused
// Every ULe must lie in detector.ule's range, [0, 12288] (e_t of a 64 x 64 x 3 frame is at most
// 12,288), so a file cannot slip past the range the configuration enforces.

#include <map>
#include <string>

#include "runtime/executive/supervisor_config.hpp"

namespace erm::sim {

inline constexpr double kMaxUle = 12288.0;

inline constexpr const char* kProductUleKey = "ule_product";

// The file's key for a supervisor's detector: ule for the paper's rule, ule_product for the
// product default, "" for any other (whose ULe the caller must give).
std::string ule_key_for(const executive::SupervisorConfig& config);

// Throws cli::InputError naming the file and field ("...: locations.A.ule: expected a number",
// "...: format: expected 'erm-thresholds/1', got ...").
std::map<char, double> read_thresholds(const std::string& path, const std::string& key = "ule");

// The ULe of one location; a file without it is an InputError naming the file, the location
// and the key ("...: locations: no location 'B' (the scenario's)"), not std::map::at's.
double read_threshold(const std::string& path, char location, const std::string& key = "ule");

}  // namespace erm::sim
