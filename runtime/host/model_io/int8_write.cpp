#include "runtime/host/model_io/int8_write.hpp"

#include <vector>

#include "algorithms/int8/model_blob.hpp"
#include "runtime/host/cli/atomic_output.hpp"
#include "runtime/host/cli/number_file.hpp"  // InputError

namespace erm::model_io {

base::Expected<std::uint64_t> write_int8_model(const std::string& path, const int8::Int8Model& model) {
  using Result = base::Expected<std::uint64_t>;
  if (const std::string problem = int8::validate_model(model); !problem.empty())
    return Result::failure(path + ": refusing to write a model the loader would refuse: " + problem);
  const std::vector<std::uint8_t> bytes = int8::serialize_model(model);
  try {
    cli::AtomicOutput out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.commit();
  } catch (const cli::InputError& e) {
    return Result::failure(e.what());
  }
  return Result::success(bytes.size());
}

}  // namespace erm::model_io
