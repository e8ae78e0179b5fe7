#pragma once
// A vector with inline, compile-time capacity and no heap. As in ETL, the capacity lives in the
// derived type only: functions take `IFixedVector<T>&` and work for any capacity without being
// templated on it. A full vector refuses (try_push_back returns false) instead of throwing.

#include <array>
#include <cstddef>
#include <type_traits>

#include "hal/base/inline_storage.hpp"

namespace erm::base {

template <class T>
class IFixedVector {
 public:
  IFixedVector(const IFixedVector&) = delete;
  IFixedVector& operator=(const IFixedVector&) = delete;  // capacities may differ: use assign()

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == capacity_; }

  T* data() noexcept { return data_; }
  const T* data() const noexcept { return data_; }
  T* begin() noexcept { return data_; }
  T* end() noexcept { return data_ + size_; }
  const T* begin() const noexcept { return data_; }
  const T* end() const noexcept { return data_ + size_; }
  // Unchecked, like std::vector; callers index below size().
  T& operator[](std::size_t i) noexcept { return data_[i]; }
  const T& operator[](std::size_t i) const noexcept { return data_[i]; }
  T& back() noexcept { return data_[size_ - 1]; }
  const T& back() const noexcept { return data_[size_ - 1]; }

  void clear() noexcept { size_ = 0; }

  [[nodiscard]] bool try_push_back(const T& value) noexcept {
    if (full()) return false;
    data_[size_++] = value;
    return true;
  }

  bool pop_back() noexcept {
    if (empty()) return false;
    --size_;
    return true;
  }

  // Copies [first, last); refuses (and leaves the vector unchanged) if it would not fit.
  [[nodiscard]] bool assign(const T* first, const T* last) noexcept {
    const auto n = static_cast<std::size_t>(last - first);
    if (n > capacity_) return false;
    for (std::size_t i = 0; i < n; ++i) data_[i] = first[i];
    size_ = n;
    return true;
  }

 protected:
  IFixedVector(T* storage, std::size_t capacity) noexcept : data_(storage), capacity_(capacity) {}
  ~IFixedVector() = default;

 private:
  T* data_;
  std::size_t size_ = 0;
  std::size_t capacity_;
};

template <class T, std::size_t Capacity>
class FixedVector final : private detail::InlineStorage<T, Capacity>, public IFixedVector<T> {
  static_assert(std::is_default_constructible_v<T>, "elements live in an inline array");
  static_assert(Capacity > 0);

 public:
  static constexpr std::size_t kCapacity = Capacity;

  FixedVector() noexcept : IFixedVector<T>(this->storage.data(), Capacity) {}
  FixedVector(const FixedVector& other) noexcept : FixedVector() { *this = other; }
  FixedVector& operator=(const FixedVector& other) noexcept {
    (void)IFixedVector<T>::assign(other.begin(), other.end());
    return *this;
  }
};

}  // namespace erm::base
