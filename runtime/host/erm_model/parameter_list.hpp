#pragma once
// "c=16.926,d=1.115,loc=-0.103,scale=25.985" <-> Params, checked against the family's names.

#include <string>

#include "algorithms/calibration/params.hpp"

namespace erm::tools {

// Throws cli::UsageError naming the bad entry; every parameter of the family must be given once.
calibration::Params parse_parameter_list(calibration::Distribution distribution, const std::string& text);

}  // namespace erm::tools
