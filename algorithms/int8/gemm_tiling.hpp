#pragma once
// The row tiling every packed GEMM kernel shares: blocks of 4 activation rows, then one block
// of the 1-3 rows left. `RowBlock::run<R>(a, lda, packed, cols, depth, d, ldd)` computes R rows
// over all columns; each kernel supplies its own (in its own translation unit, compiled for its
// ISA, so the instantiations never mix).

#include <cstddef>
#include <cstdint>

namespace erm::int8 {

template <class RowBlock>
inline void for_row_blocks(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols,
                           int depth, std::int32_t* d, std::size_t ldd) noexcept {
  int p = 0;
  for (; p + 4 <= rows; p += 4)
    RowBlock::template run<4>(a + static_cast<std::size_t>(p) * lda, lda, packed, cols, depth,
                              d + static_cast<std::size_t>(p) * ldd, ldd);
  const std::uint8_t* a_rest = a + static_cast<std::size_t>(p) * lda;
  std::int32_t* d_rest = d + static_cast<std::size_t>(p) * ldd;
  switch (rows - p) {
    case 3: RowBlock::template run<3>(a_rest, lda, packed, cols, depth, d_rest, ldd); break;
    case 2: RowBlock::template run<2>(a_rest, lda, packed, cols, depth, d_rest, ldd); break;
    case 1: RowBlock::template run<1>(a_rest, lda, packed, cols, depth, d_rest, ldd); break;
    default: break;
  }
}

}  // namespace erm::int8
