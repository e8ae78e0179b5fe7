#pragma once
// The int8 model blob (.ermq, algorithms/int8/model_blob.hpp) on disk: read whole and checked,
// or written through a temporary file renamed into place (cli::AtomicOutput).

#include <string>

#include "algorithms/int8/int8_model.hpp"
#include "runtime/model_io/outcome.hpp"

namespace erm::model_io {

// Model files are told apart by name: .ermq is the int8 blob, anything else safetensors.
bool is_int8_model_path(const std::string& path) noexcept;

Outcome<int8::Int8Model> read_int8_model(const std::string& path);
Outcome<std::uint64_t> write_int8_model(const std::string& path, const int8::Int8Model& model);

}  // namespace erm::model_io
