#pragma once
// A FIFO ring with inline, compile-time capacity and no heap, capacity-erased like IFixedVector.
// Two ways to add: `push` keeps the newest values (overwrites the oldest when full: a sliding
// window), `try_push` refuses when full (a queue that must not lose data).

#include <array>
#include <cstddef>
#include <type_traits>

#include "hal/base/inline_storage.hpp"

namespace erm::base {

template <class T>
class IRingBuffer {
 public:
  IRingBuffer(const IRingBuffer&) = delete;
  IRingBuffer& operator=(const IRingBuffer&) = delete;

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == capacity_; }

  // i = 0 is the oldest element, size() - 1 the newest. Unchecked; callers index below size().
  T& operator[](std::size_t i) noexcept { return data_[wrap(head_ + i)]; }
  const T& operator[](std::size_t i) const noexcept { return data_[wrap(head_ + i)]; }
  const T& front() const noexcept { return data_[head_]; }
  const T& back() const noexcept { return (*this)[size_ - 1]; }

  void clear() noexcept { head_ = size_ = 0; }

  // Appends; when full, drops the oldest. Returns true if something was dropped.
  bool push(const T& value) noexcept {
    if (full()) {
      data_[head_] = value;
      head_ = wrap(head_ + 1);
      return true;
    }
    data_[wrap(head_ + size_)] = value;
    ++size_;
    return false;
  }

  [[nodiscard]] bool try_push(const T& value) noexcept {
    if (full()) return false;
    (void)push(value);
    return true;
  }

  // Removes the oldest element into `out`; false when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    if (empty()) return false;
    out = data_[head_];
    head_ = wrap(head_ + 1);
    --size_;
    return true;
  }

 protected:
  IRingBuffer(T* storage, std::size_t capacity) noexcept : data_(storage), capacity_(capacity) {}
  ~IRingBuffer() = default;

 private:
  std::size_t wrap(std::size_t i) const noexcept { return i >= capacity_ ? i - capacity_ : i; }

  T* data_;
  std::size_t capacity_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

template <class T, std::size_t Capacity>
class RingBuffer final : private detail::InlineStorage<T, Capacity>, public IRingBuffer<T> {
  static_assert(std::is_default_constructible_v<T>, "elements live in an inline array");
  static_assert(Capacity > 0);

 public:
  static constexpr std::size_t kCapacity = Capacity;
  RingBuffer() noexcept : IRingBuffer<T>(this->storage.data(), Capacity) {}
};

}  // namespace erm::base
