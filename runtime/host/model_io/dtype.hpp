#pragma once
// The element types a safetensors header may name, with their byte sizes.
// Sub-byte types of newer library versions (F4, F6_*) are not supported: their size is not a
// whole number of bytes per element, and nothing here produces them.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace erm::model_io {

// Declared in the Rust library's order (`Dtype` in safetensors/src/tensor.rs), which it keeps
// sorted by alignment: its writer lays tensors out by descending enumerator, then by name, and
// ours does the same so the bytes agree (see layout_rank).
enum class Dtype : std::uint8_t {
  boolean,
  u8,
  i8,
  f8_e5m2,
  f8_e4m3,
  f8_e8m0,
  i16,
  u16,
  f16,
  bf16,
  i32,
  u32,
  f32,
  f64,
  i64,
  u64,
};

// The header's spelling: "BOOL", "U8", ..., "F32", "BF16".
std::string_view dtype_name(Dtype dtype) noexcept;

// Bytes per element: 1, 2, 4 or 8.
std::size_t dtype_size(Dtype dtype) noexcept;

// The header spelling back to a Dtype (exact, case-sensitive); nullopt if unknown.
std::optional<Dtype> parse_dtype(std::string_view name) noexcept;

// Larger means earlier in the data buffer.
inline constexpr int layout_rank(Dtype dtype) noexcept { return static_cast<int>(dtype); }

}  // namespace erm::model_io
