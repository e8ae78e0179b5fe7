#pragma once
// The int8 model blob (.ermq, algorithms/int8/model_blob.hpp) on disk, as the firmware loads it
// at start-up: read whole under a size cap and checked; errors are values naming the file.
// (Writing one is host work: runtime/host/model_io/int8_write.hpp.)

#include <string>

#include "algorithms/int8/int8_model.hpp"
#include "hal/base/expected.hpp"

namespace erm::model_io {

// Model files are told apart by name: .ermq is the int8 blob, anything else safetensors.
bool is_int8_model_path(const std::string& path) noexcept;

base::Expected<int8::Int8Model> read_int8_model(const std::string& path);

}  // namespace erm::model_io
