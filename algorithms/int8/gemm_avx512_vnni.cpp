// AVX-512 VNNI: vpdpbusd multiplies 4 uint8 activations by 4 int8 weights and adds the four
// products to an int32 lane, exactly (no intermediate saturation), 16 lanes per instruction.
//
// B is packed in panels of 16 columns; within a panel, depth quads follow each other and each
// quad is 16 columns x 4 bytes = one 64-byte vector: packed[(panel, quad)][col][k % 4]. One
// broadcast of 4 activation bytes then feeds 16 output columns, so no horizontal sums are
// needed. The microkernel keeps ROWS x PANELS accumulators (up to 4 x 4 = 16 zmm).
#include <immintrin.h>

#include <algorithm>
#include <cstring>

#include "algorithms/int8/gemm.hpp"
#include "algorithms/int8/gemm_tiling.hpp"

namespace erm::int8 {
namespace {

constexpr int kPanel = 16;

int panels_of(int cols) noexcept { return (cols + kPanel - 1) / kPanel; }

std::size_t packed_size(int cols, int depth) noexcept {
  return static_cast<std::size_t>(panels_of(cols)) * kPanel * static_cast<std::size_t>(depth);
}

void pack(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept {
  const int quads = depth / 4;
  for (int j = 0; j < panels_of(cols); ++j)
    for (int q = 0; q < quads; ++q)
      for (int cc = 0; cc < kPanel; ++cc)
        for (int kk = 0; kk < 4; ++kk) {
          const int c = j * kPanel + cc;
          *out++ = c < cols ? b[static_cast<std::size_t>(c) * static_cast<std::size_t>(depth) + static_cast<std::size_t>(4 * q + kk)] : 0;
        }
}

template <int Rows, int Panels>
void block(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, std::size_t panel_stride, int quads,
           std::int32_t* d, std::size_t ldd, int cols_left) noexcept {
  __m512i acc[Rows][Panels];
  for (int r = 0; r < Rows; ++r)
    for (int j = 0; j < Panels; ++j) acc[r][j] = _mm512_setzero_si512();
  for (int q = 0; q < quads; ++q) {
    __m512i w[Panels];
    for (int j = 0; j < Panels; ++j)
      w[j] = _mm512_loadu_si512(packed + static_cast<std::size_t>(j) * panel_stride + static_cast<std::size_t>(q) * 64);
    for (int r = 0; r < Rows; ++r) {
      std::int32_t quad;
      std::memcpy(&quad, a + static_cast<std::size_t>(r) * lda + static_cast<std::size_t>(4 * q), 4);
      const __m512i x = _mm512_set1_epi32(quad);
      for (int j = 0; j < Panels; ++j) acc[r][j] = _mm512_dpbusd_epi32(acc[r][j], x, w[j]);
    }
  }
  for (int j = 0; j < Panels; ++j) {
    const int n = std::min(kPanel, cols_left - j * kPanel);
    const __mmask16 mask = static_cast<__mmask16>(n >= 16 ? 0xFFFF : (1u << n) - 1u);
    for (int r = 0; r < Rows; ++r)
      _mm512_mask_storeu_epi32(d + static_cast<std::size_t>(r) * ldd + static_cast<std::size_t>(j * kPanel), mask, acc[r][j]);
  }
}

template <int Rows>
void row_block(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int cols, int depth, std::int32_t* d,
               std::size_t ldd) noexcept {
  const std::size_t panel_stride = static_cast<std::size_t>(kPanel) * static_cast<std::size_t>(depth);
  const int panels = panels_of(cols), quads = depth / 4;
  int j = 0;
  for (; j + 4 <= panels; j += 4)
    block<Rows, 4>(a, lda, packed + static_cast<std::size_t>(j) * panel_stride, panel_stride, quads,
                   d + static_cast<std::size_t>(j * kPanel), ldd, cols - j * kPanel);
  const std::int8_t* rest = packed + static_cast<std::size_t>(j) * panel_stride;
  std::int32_t* d_rest = d + static_cast<std::size_t>(j * kPanel);
  const int left = cols - j * kPanel;
  switch (panels - j) {
    case 3: block<Rows, 3>(a, lda, rest, panel_stride, quads, d_rest, ldd, left); break;
    case 2: block<Rows, 2>(a, lda, rest, panel_stride, quads, d_rest, ldd, left); break;
    case 1: block<Rows, 1>(a, lda, rest, panel_stride, quads, d_rest, ldd, left); break;
    default: break;
  }
}

struct Rows {
  template <int R>
  static void run(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int cols, int depth,
                  std::int32_t* d, std::size_t ldd) noexcept {
    row_block<R>(a, lda, packed, cols, depth, d, ldd);
  }
};

void gemm(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols, int depth,
          std::int32_t* d, std::size_t ldd) noexcept {
  for_row_blocks<Rows>(a, lda, packed, rows, cols, depth, d, ldd);
}

constexpr GemmKernel kAvx512Vnni{KernelIsa::avx512_vnni, packed_size, pack, gemm};

}  // namespace

const GemmKernel& avx512_vnni_kernel() noexcept { return kAvx512Vnni; }

}  // namespace erm::int8
