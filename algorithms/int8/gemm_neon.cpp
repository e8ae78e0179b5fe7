// aarch64 NEON. NEON multiplies signed by signed (sdot) or unsigned by unsigned (udot), not
// unsigned by signed, so the activations are shifted to int8 on load (a - 128, an XOR of the
// top bit) and each column's weight sum restores the offset: sum a w = sum (a - 128) w + 128 sum w.
// The column sums lead the packed buffer.
//
//   neon           vmull_s8 (int8 x int8 -> int16, exact: |product| <= 16,384) and vpadalq_s16
//                  (pairwise into int32); with no weight -128, two products summed in int16
//                  first (vmlal_high_s8); plain [cols][depth] weights; blocks of 2 rows x 4
//                  columns of dot products, each summed across lanes at the end.
//   neon-dotprod   sdot (ARMv8.2 dot product: 4 int8 products into an int32 lane): weights
//                  packed in panels of 4 columns, each depth quad of a panel one 16-byte vector
//                  ([col][k % 4]), so vdotq_laneq_s32 with one 4-byte activation quad updates 4
//                  columns at once; 4 rows x 4 panels of accumulators.
#include <arm_neon.h>
#include <sys/auxv.h>

#include <algorithm>
#include <cstring>

#include "algorithms/int8/gemm.hpp"
#include "algorithms/int8/gemm_tiling.hpp"

#ifndef HWCAP_ASIMDDP
#define HWCAP_ASIMDDP (1 << 20)
#endif

namespace erm::int8 {
namespace {

std::size_t sums_bytes(int cols) noexcept { return static_cast<std::size_t>(cols) * sizeof(std::int32_t); }

void write_column_sums(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept {
  for (int c = 0; c < cols; ++c) {
    std::int32_t s = 0;
    for (int k = 0; k < depth; ++k) s += b[static_cast<std::size_t>(c) * static_cast<std::size_t>(depth) + static_cast<std::size_t>(k)];
    std::memcpy(out + static_cast<std::size_t>(c) * sizeof s, &s, sizeof s);
  }
}

std::int32_t column_sum(const std::int8_t* packed, int c) noexcept {
  std::int32_t s;
  std::memcpy(&s, packed + static_cast<std::size_t>(c) * sizeof s, sizeof s);
  return s;
}

// ---- neon: widening multiplies ----

// Layout: the column sums, one flag byte (and padding to 4), the plain [cols][depth] weights.
// The flag says no weight is -128 (the quantiser's symmetric weights never are): then two
// products x w, each at most 128 x 127 in magnitude, fit one int16 together, and the kernel
// adds them in pairs (vmlal) before widening -- a third fewer instructions in its inner loop.
constexpr std::size_t kFlagBytes = 4;

std::size_t plain_size(int cols, int depth) noexcept {
  return sums_bytes(cols) + kFlagBytes + static_cast<std::size_t>(cols) * static_cast<std::size_t>(depth);
}

void plain_pack(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept {
  const std::size_t count = static_cast<std::size_t>(cols) * static_cast<std::size_t>(depth);
  write_column_sums(b, cols, depth, out);
  std::int8_t* flag = out + sums_bytes(cols);
  std::memset(flag, 0, kFlagBytes);
  flag[0] = std::find(b, b + count, std::int8_t{-128}) == b + count ? 1 : 0;
  std::memcpy(flag + kFlagBytes, b, count);
}

// Rows x Cols dot products at once: each activation vector loaded (and shifted) once serves
// Cols weight columns, each weight vector Rows activation rows, and four columns' sums are
// reduced and stored together. One product at a time took 35.4 M instructions per monitoring
// tick on an A53 (qemu plugin, docs/ecu.md); 2 x 4 blocks take 20.3 M, and 18.9 M Paired (two
// products summed in int16, exact when no weight is -128: plain_pack's flag). The depth's
// remainder (a multiple of 4 below 16) by scalars.
template <int Rows, int Cols, bool Paired>
void neon_block(const std::uint8_t* a, std::size_t lda, const std::int8_t* b, std::size_t depth, const std::int8_t* packed,
                int col, std::int32_t* d, std::size_t ldd) noexcept {
  const uint8x16_t flip = vdupq_n_u8(0x80);
  int32x4_t acc[Rows][Cols];
  for (int r = 0; r < Rows; ++r)
    for (int c = 0; c < Cols; ++c) acc[r][c] = vdupq_n_s32(0);
  std::size_t k = 0;
  for (; k + 16 <= depth; k += 16) {
    int8x16_t x[Rows];
    for (int r = 0; r < Rows; ++r) x[r] = vreinterpretq_s8_u8(veorq_u8(vld1q_u8(a + static_cast<std::size_t>(r) * lda + k), flip));
    for (int c = 0; c < Cols; ++c) {
      const int8x16_t w = vld1q_s8(b + static_cast<std::size_t>(c) * depth + k);
      for (int r = 0; r < Rows; ++r) {
        if constexpr (Paired) {  // the two halves' products summed in int16 (no weight is -128)
          acc[r][c] = vpadalq_s16(acc[r][c], vmlal_high_s8(vmull_s8(vget_low_s8(x[r]), vget_low_s8(w)), x[r], w));
        } else {
          acc[r][c] = vpadalq_s16(acc[r][c], vmull_s8(vget_low_s8(x[r]), vget_low_s8(w)));
          acc[r][c] = vpadalq_s16(acc[r][c], vmull_high_s8(x[r], w));
        }
      }
    }
  }
  for (int r = 0; r < Rows; ++r) {
    std::int32_t* dr = d + static_cast<std::size_t>(r) * ldd;
    if constexpr (Cols == 4) {
      if (k == depth) {  // no scalar remainder (the VAE's case): four sums at once, plus 128 x the column sums
        const int32x4_t sums = vpaddq_s32(vpaddq_s32(acc[r][0], acc[r][1]), vpaddq_s32(acc[r][2], acc[r][3]));
        const int32x4_t offsets = vreinterpretq_s32_s8(vld1q_s8(packed + static_cast<std::size_t>(col) * sizeof(std::int32_t)));
        vst1q_s32(dr, vaddq_s32(sums, vshlq_n_s32(offsets, 7)));
        continue;
      }
    }
    for (int c = 0; c < Cols; ++c) {
      const std::uint8_t* ar = a + static_cast<std::size_t>(r) * lda;
      const std::int8_t* bc = b + static_cast<std::size_t>(c) * depth;
      std::int32_t sum = vaddvq_s32(acc[r][c]);
      for (std::size_t kk = k; kk < depth; ++kk) sum += (static_cast<std::int32_t>(ar[kk]) - 128) * bc[kk];
      dr[c] = sum + 128 * column_sum(packed, col + c);
    }
  }
}

// Blocks of 2 rows x 4 columns; the last row and the last columns in smaller blocks.
template <int Rows, bool Paired>
void neon_rows(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int cols, std::size_t depth,
               std::int32_t* d, std::size_t ldd) noexcept {
  const std::int8_t* b = packed + sums_bytes(cols) + kFlagBytes;
  int c = 0;
  for (; c + 4 <= cols; c += 4)
    neon_block<Rows, 4, Paired>(a, lda, b + static_cast<std::size_t>(c) * depth, depth, packed, c, d + c, ldd);
  for (; c < cols; ++c)
    neon_block<Rows, 1, Paired>(a, lda, b + static_cast<std::size_t>(c) * depth, depth, packed, c, d + c, ldd);
}

template <bool Paired>
void neon_gemm_with(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols, std::size_t depth,
                    std::int32_t* d, std::size_t ldd) noexcept {
  int p = 0;
  for (; p + 2 <= rows; p += 2)
    neon_rows<2, Paired>(a + static_cast<std::size_t>(p) * lda, lda, packed, cols, depth, d + static_cast<std::size_t>(p) * ldd, ldd);
  if (p < rows) neon_rows<1, Paired>(a + static_cast<std::size_t>(p) * lda, lda, packed, cols, depth, d + static_cast<std::size_t>(p) * ldd, ldd);
}

void neon_gemm(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols, int depth,
               std::int32_t* d, std::size_t ldd) noexcept {
  const bool paired = packed[sums_bytes(cols)] != 0;
  if (paired) neon_gemm_with<true>(a, lda, packed, rows, cols, static_cast<std::size_t>(depth), d, ldd);
  else neon_gemm_with<false>(a, lda, packed, rows, cols, static_cast<std::size_t>(depth), d, ldd);
}

// ---- neon-dotprod: sdot ----

constexpr int kPanel = 4;
int panels_of(int cols) noexcept { return (cols + kPanel - 1) / kPanel; }

std::size_t dot_size(int cols, int depth) noexcept {
  return sums_bytes(cols) + static_cast<std::size_t>(panels_of(cols)) * kPanel * static_cast<std::size_t>(depth);
}

void dot_pack(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept {
  write_column_sums(b, cols, depth, out);
  out += sums_bytes(cols);
  for (int j = 0; j < panels_of(cols); ++j)
    for (int q = 0; q < depth / 4; ++q)
      for (int cc = 0; cc < kPanel; ++cc)
        for (int kk = 0; kk < 4; ++kk) {
          const int c = j * kPanel + cc;
          *out++ = c < cols ? b[static_cast<std::size_t>(c) * static_cast<std::size_t>(depth) + static_cast<std::size_t>(4 * q + kk)] : 0;
        }
}

template <int Rows, int Panels>
__attribute__((target("arch=armv8.2-a+dotprod"))) void dot_block(const std::uint8_t* a, std::size_t lda, const std::int8_t* panels,
                                                                 std::size_t panel_stride, int depth, std::int32_t* d, std::size_t ldd,
                                                                 int cols_left) noexcept {
  int32x4_t acc[Rows][Panels];
  for (int r = 0; r < Rows; ++r)
    for (int j = 0; j < Panels; ++j) acc[r][j] = vdupq_n_s32(0);
  const uint8x16_t flip = vdupq_n_u8(0x80);
  for (int k = 0; k < depth; k += 16) {  // four quads per step; depth is a multiple of 4
    const int quads = std::min(4, (depth - k) / 4);
    int8x16_t x[Rows];
    for (int r = 0; r < Rows; ++r) {
      std::uint8_t chunk[16] = {};
      std::memcpy(chunk, a + static_cast<std::size_t>(r) * lda + static_cast<std::size_t>(k), static_cast<std::size_t>(4 * quads));
      x[r] = vreinterpretq_s8_u8(veorq_u8(vld1q_u8(chunk), flip));
    }
    for (int q = 0; q < quads; ++q) {
      int8x16_t w[Panels];
      for (int j = 0; j < Panels; ++j)
        w[j] = vld1q_s8(panels + static_cast<std::size_t>(j) * panel_stride + static_cast<std::size_t>(k / 4 + q) * 16);
      for (int r = 0; r < Rows; ++r)
        for (int j = 0; j < Panels; ++j) {
          switch (q) {
            case 0: acc[r][j] = vdotq_laneq_s32(acc[r][j], w[j], x[r], 0); break;
            case 1: acc[r][j] = vdotq_laneq_s32(acc[r][j], w[j], x[r], 1); break;
            case 2: acc[r][j] = vdotq_laneq_s32(acc[r][j], w[j], x[r], 2); break;
            default: acc[r][j] = vdotq_laneq_s32(acc[r][j], w[j], x[r], 3); break;
          }
        }
    }
  }
  for (int j = 0; j < Panels; ++j) {
    const int n = std::min(kPanel, cols_left - j * kPanel);
    for (int r = 0; r < Rows; ++r) {
      std::int32_t lanes[kPanel];
      vst1q_s32(lanes, acc[r][j]);
      std::memcpy(d + static_cast<std::size_t>(r) * ldd + static_cast<std::size_t>(j * kPanel), lanes,
                  sizeof(std::int32_t) * static_cast<std::size_t>(n));
    }
  }
}

template <int Rows>
void dot_rows(const std::uint8_t* a, std::size_t lda, const std::int8_t* panels, int cols, int depth, std::int32_t* d,
              std::size_t ldd) noexcept {
  const std::size_t panel_stride = static_cast<std::size_t>(kPanel) * static_cast<std::size_t>(depth);
  const int count = panels_of(cols);
  int j = 0;
  for (; j + 4 <= count; j += 4)
    dot_block<Rows, 4>(a, lda, panels + static_cast<std::size_t>(j) * panel_stride, panel_stride, depth,
                       d + static_cast<std::size_t>(j * kPanel), ldd, cols - j * kPanel);
  const std::int8_t* rest = panels + static_cast<std::size_t>(j) * panel_stride;
  std::int32_t* d_rest = d + static_cast<std::size_t>(j * kPanel);
  const int left = cols - j * kPanel;
  switch (count - j) {
    case 3: dot_block<Rows, 3>(a, lda, rest, panel_stride, depth, d_rest, ldd, left); break;
    case 2: dot_block<Rows, 2>(a, lda, rest, panel_stride, depth, d_rest, ldd, left); break;
    case 1: dot_block<Rows, 1>(a, lda, rest, panel_stride, depth, d_rest, ldd, left); break;
    default: break;
  }
}

struct Rows {
  template <int R>
  static void run(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int cols, int depth,
                  std::int32_t* d, std::size_t ldd) noexcept {
    dot_rows<R>(a, lda, packed, cols, depth, d, ldd);
  }
};

void dot_gemm(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols, int depth,
              std::int32_t* d, std::size_t ldd) noexcept {
  const std::int8_t* panels = packed + sums_bytes(cols);
  for_row_blocks<Rows>(a, lda, panels, rows, cols, depth, d, ldd);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) d[static_cast<std::size_t>(r) * ldd + static_cast<std::size_t>(c)] += 128 * column_sum(packed, c);
}

constexpr GemmKernel kNeon{KernelIsa::neon, plain_size, plain_pack, neon_gemm};
constexpr GemmKernel kNeonDot{KernelIsa::neon_dotprod, dot_size, dot_pack, dot_gemm};

}  // namespace

const GemmKernel& neon_kernel() noexcept { return kNeon; }
const GemmKernel& neon_dotprod_kernel() noexcept { return kNeonDot; }
bool cpu_has_dotprod() noexcept { return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0; }

}  // namespace erm::int8
