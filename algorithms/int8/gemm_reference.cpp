// The scalar reference: the definition every other kernel is tested against.
#include <cstring>

#include "algorithms/int8/gemm.hpp"

namespace erm::int8 {
namespace {

std::size_t plain_size(int cols, int depth) noexcept { return static_cast<std::size_t>(cols) * static_cast<std::size_t>(depth); }

void plain_pack(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept {
  std::memcpy(out, b, plain_size(cols, depth));
}

void reference_gemm(const std::uint8_t* a, std::size_t lda, const std::int8_t* b, int rows, int cols, int depth,
                    std::int32_t* d, std::size_t ldd) noexcept {
  const auto k_count = static_cast<std::size_t>(depth);
  for (std::size_t p = 0; p < static_cast<std::size_t>(rows); ++p)
    for (std::size_t c = 0; c < static_cast<std::size_t>(cols); ++c) {
      const std::uint8_t* ap = a + p * lda;
      const std::int8_t* bc = b + c * k_count;
      std::int32_t sum = 0;
      for (std::size_t k = 0; k < k_count; ++k) sum += std::int32_t{ap[k]} * std::int32_t{bc[k]};
      d[p * ldd + c] = sum;
    }
}

constexpr GemmKernel kReference{KernelIsa::reference, plain_size, plain_pack, reference_gemm};

}  // namespace

const GemmKernel& reference_kernel() noexcept { return kReference; }

}  // namespace erm::int8
