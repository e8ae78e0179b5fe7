#pragma once
// Base-from-member: the inline array of a fixed-capacity container lives in a base class that
// is constructed before the capacity-erased base which points into it.

#include <array>
#include <cstddef>

namespace erm::base::detail {

template <class T, std::size_t Capacity>
struct InlineStorage {
  std::array<T, Capacity> storage{};
};

}  // namespace erm::base::detail
