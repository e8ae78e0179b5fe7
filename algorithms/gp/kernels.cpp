#include "algorithms/gp/kernels.hpp"

namespace erm::gp {

const char* to_string(KernelKind kind) noexcept {
  switch (kind) {
    case KernelKind::matern52: return "matern52";
    case KernelKind::matern32: return "matern32";
    case KernelKind::squared_exponential: return "squared_exponential";
  }
  return "unknown";
}

}  // namespace erm::gp
