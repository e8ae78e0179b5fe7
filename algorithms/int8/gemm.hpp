#pragma once
// The one inner operation of every int8 layer: D[p][c] = sum_k A[p][k] * B[c][k], with A the
// activations as uint8 (the int8 value + 128, i.e. offset into [0, 255]) and B the int8
// weights, A row-major with the depth k contiguous, D int32 row-major. Exact integer
// arithmetic: every implementation returns the same D bit for bit (255 * 127 * depth fits an
// int32 for depths below 66,000; the VAE's largest is 2,048).
//
// Each implementation keeps B in its own packed layout, made once at load (pack); the
// reference's is plain [cols][depth]. Depths must be multiples of 4 (the VAE's all are).
//
// Implementations: the scalar reference (defines the result), AVX2 (int16 multiply-add) and
// AVX-512 VNNI (vpdpbusd) on x86-64, NEON (and its dot-product extension) on aarch64; the best
// one this CPU runs is chosen at run time.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace erm::int8 {

enum class KernelIsa : std::uint8_t { reference,
                                      avx2,
                                      avx512_vnni,
                                      neon,
                                      neon_dotprod };

struct GemmKernel {
  KernelIsa isa;
  // Bytes of B packed for `cols` x `depth`.
  std::size_t (*packed_size)(int cols, int depth) noexcept;
  // b: plain [cols][depth] -> out: packed_size bytes.
  void (*pack)(const std::int8_t* b, int cols, int depth, std::int8_t* out) noexcept;
  // a: rows x depth (row stride lda); d: rows x cols (row stride ldd).
  void (*gemm)(const std::uint8_t* a, std::size_t lda, const std::int8_t* packed, int rows, int cols, int depth,
               std::int32_t* d, std::size_t ldd) noexcept;
};

std::string_view to_string(KernelIsa isa) noexcept;
bool isa_supported(KernelIsa isa) noexcept;  // compiled in and this CPU has it
KernelIsa best_isa() noexcept;
// Precondition: isa_supported(isa).
const GemmKernel& gemm_kernel(KernelIsa isa) noexcept;

const GemmKernel& reference_kernel() noexcept;
#if defined(__x86_64__)
const GemmKernel& avx2_kernel() noexcept;
const GemmKernel& avx512_vnni_kernel() noexcept;
#elif defined(__aarch64__)
const GemmKernel& neon_kernel() noexcept;
const GemmKernel& neon_dotprod_kernel() noexcept;
bool cpu_has_dotprod() noexcept;
#endif

}  // namespace erm::int8
