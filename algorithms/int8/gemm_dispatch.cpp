// Which kernel runs: the best one compiled in that the CPU reports it supports.
#include "algorithms/int8/gemm.hpp"

namespace erm::int8 {

std::string_view to_string(KernelIsa isa) noexcept {
  switch (isa) {
    case KernelIsa::reference: return "reference";
    case KernelIsa::avx2: return "avx2";
    case KernelIsa::avx512_vnni: return "avx512-vnni";
    case KernelIsa::neon: return "neon";
    case KernelIsa::neon_dotprod: return "neon-dotprod";
  }
  return "?";
}

bool isa_supported(KernelIsa isa) noexcept {
  switch (isa) {
    case KernelIsa::reference: return true;
#if defined(__x86_64__)
    case KernelIsa::avx2: return __builtin_cpu_supports("avx2");
    case KernelIsa::avx512_vnni:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vnni");
#elif defined(__aarch64__)
    case KernelIsa::neon: return true;  // Advanced SIMD is mandatory on aarch64
    case KernelIsa::neon_dotprod: return cpu_has_dotprod();
#endif
    default: return false;
  }
}

KernelIsa best_isa() noexcept {
  for (const KernelIsa isa : {KernelIsa::avx512_vnni, KernelIsa::avx2, KernelIsa::neon_dotprod, KernelIsa::neon})
    if (isa_supported(isa)) return isa;
  return KernelIsa::reference;
}

const GemmKernel& gemm_kernel(KernelIsa isa) noexcept {
  switch (isa) {
#if defined(__x86_64__)
    case KernelIsa::avx2: return avx2_kernel();
    case KernelIsa::avx512_vnni: return avx512_vnni_kernel();
#elif defined(__aarch64__)
    case KernelIsa::neon: return neon_kernel();
    case KernelIsa::neon_dotprod: return neon_dotprod_kernel();
#endif
    default: return reference_kernel();
  }
}

}  // namespace erm::int8
