#pragma once
// The detection thresholds file (runtime/models/vae.thresholds.json, toolchain/ship-model.sh):
//   {"format": "erm-thresholds/1", ..., "locations": {"A": {"ule": 248.6, ...}, ...}}
// ULe per location letter, on the 0-255 e_t scale.

#include <map>
#include <string>

namespace erm::sim {

// Throws cli::InputError naming the file and field ("...: locations.A.ule: expected a number").
std::map<char, double> read_thresholds(const std::string& path);

}  // namespace erm::sim
