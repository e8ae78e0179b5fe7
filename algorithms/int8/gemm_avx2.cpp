// AVX2: no exact 8-bit multiply-add (vpmaddubsw saturates its int16 pair sums), so weights are
// widened to int16 once at pack time and vpmaddwd multiplies int16 pairs into int32 lanes,
// exactly, 8 lanes per instruction.
//
// B is packed in panels of 8 columns; within a panel, depth pairs follow each other and each
// pair is 8 columns x 2 int16 = one 32-byte vector: packed[(panel, pair)][col][k % 2]. A
// broadcast of two activations (as int16) feeds 8 output columns. Microkernel: up to 4 rows x
// 3 panels = 12 accumulators of the 16 ymm registers.
#include <immintrin.h>

#include <algorithm>
#include <cstring>

#include "algorithms/int8/gemm.hpp"
#include "algorithms/int8/gemm_tiling.hpp"

namespace erm::int8 {
namespace {

constexpr int kPanel = 8;

int panels_of(int cols) noexcept { return (cols + kPanel - 1) / kPanel; }

std::size_t packed_size(int cols, int depth) noexcept {
  return static_cast<std::size_t>(panels_of(cols)) * kPanel * static_cast<std::size_t>(depth) * sizeof(std::int16_t);
}

void pack(const std::int8_t* b, int cols, int depth, std::int8_t* out_bytes) noexcept {
  const int pairs = depth / 2;
  std::size_t at = 0;
  for (int j = 0; j < panels_of(cols); ++j)
    for (int q = 0; q < pairs; ++q)
      for (int cc = 0; cc < kPanel; ++cc)
        for (int kk = 0; kk < 2; ++kk) {
          const int c = j * kPanel + cc;
          const std::int16_t v =
              c < cols ? b[static_cast<std::size_t>(c) * static_cast<std::size_t>(depth) + static_cast<std::size_t>(2 * q + kk)] : 0;
          std::memcpy(out_bytes + at, &v, sizeof v);
          at += sizeof v;
        }
}

template <int Rows, int Panels>
void block(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, std::size_t panel_stride, int pairs,
           std::int32_t* d, std::size_t ldd, int cols_left) noexcept {
  __m256i acc[Rows][Panels];
  for (int r = 0; r < Rows; ++r)
    for (int j = 0; j < Panels; ++j) acc[r][j] = _mm256_setzero_si256();
  for (int q = 0; q < pairs; ++q) {
    __m256i w[Panels];
    for (int j = 0; j < Panels; ++j)
      w[j] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(packed + static_cast<std::size_t>(j) * panel_stride +
                                                                 static_cast<std::size_t>(q) * 32));
    for (int r = 0; r < Rows; ++r) {
      const std::uint8_t* ar = a + static_cast<std::size_t>(r) * lda + static_cast<std::size_t>(2 * q);
      const __m256i x = _mm256_set1_epi32(static_cast<int>(std::uint32_t{ar[0]} | (std::uint32_t{ar[1]} << 16)));
      for (int j = 0; j < Panels; ++j) acc[r][j] = _mm256_add_epi32(acc[r][j], _mm256_madd_epi16(x, w[j]));
    }
  }
  for (int j = 0; j < Panels; ++j) {
    const int n = std::min(kPanel, cols_left - j * kPanel);
    for (int r = 0; r < Rows; ++r) {
      std::int32_t* out = d + static_cast<std::size_t>(r) * ldd + static_cast<std::size_t>(j * kPanel);
      if (n == kPanel) {
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out), acc[r][j]);
      } else {
        alignas(32) std::int32_t lanes[kPanel];
        _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), acc[r][j]);
        std::memcpy(out, lanes, sizeof(std::int32_t) * static_cast<std::size_t>(n));
      }
    }
  }
}

template <int Rows>
void row_block(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int cols, int depth, std::int32_t* d,
               std::size_t ldd) noexcept {
  const std::size_t panel_stride = static_cast<std::size_t>(kPanel) * static_cast<std::size_t>(depth) * sizeof(std::int16_t);
  const int panels = panels_of(cols), pairs = depth / 2;
  int j = 0;
  for (; j + 3 <= panels; j += 3)
    block<Rows, 3>(a, lda, packed + static_cast<std::size_t>(j) * panel_stride, panel_stride, pairs,
                   d + static_cast<std::size_t>(j * kPanel), ldd, cols - j * kPanel);
  const std::int8_t* rest = packed + static_cast<std::size_t>(j) * panel_stride;
  std::int32_t* d_rest = d + static_cast<std::size_t>(j * kPanel);
  const int left = cols - j * kPanel;
  switch (panels - j) {
    case 2: block<Rows, 2>(a, lda, rest, panel_stride, pairs, d_rest, ldd, left); break;
    case 1: block<Rows, 1>(a, lda, rest, panel_stride, pairs, d_rest, ldd, left); break;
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

constexpr GemmKernel kAvx2{KernelIsa::avx2, packed_size, pack, gemm};

}  // namespace

const GemmKernel& avx2_kernel() noexcept { return kAvx2; }

}  // namespace erm::int8
