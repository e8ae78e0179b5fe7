#include <catch2/catch.hpp>

#include <span>
#include <string>

#include "hal/base/crc32.hpp"
#include "hal/base/fixed_vector.hpp"
#include "hal/base/ring_buffer.hpp"
#include "hal/base/status.hpp"
#include "tests/support/alloc_counter.hpp"

using erm::base::FixedVector;
using erm::base::IFixedVector;
using erm::base::IRingBuffer;
using erm::base::RingBuffer;

namespace {
// Takes any capacity: the point of the capacity-erased base.
int sum(const IFixedVector<int>& v) {
  int s = 0;
  for (int x : v) s += x;
  return s;
}
double oldest(const IRingBuffer<double>& r) { return r.front(); }
}  // namespace

TEST_CASE("FixedVector fills to capacity, then refuses without changing") {
  FixedVector<int, 3> v;
  REQUIRE(v.empty());
  REQUIRE(v.try_push_back(1));
  REQUIRE(v.try_push_back(2));
  REQUIRE(v.try_push_back(3));
  REQUIRE(v.full());
  REQUIRE_FALSE(v.try_push_back(4));
  REQUIRE(v.size() == 3);
  REQUIRE(sum(v) == 6);
  REQUIRE(v.back() == 3);
  REQUIRE(v.pop_back());
  REQUIRE(v.size() == 2);
  v.clear();
  REQUIRE_FALSE(v.pop_back());
}

TEST_CASE("FixedVector copies own their storage") {
  FixedVector<int, 4> a;
  const int two[] = {1, 2};
  REQUIRE(a.assign(two, two + 2));
  FixedVector<int, 4> b = a;
  b[0] = 9;
  REQUIRE(a[0] == 1);
  REQUIRE(b.data() != a.data());
  a = b;
  REQUIRE(a[0] == 9);
  REQUIRE(a.size() == 2);
}

TEST_CASE("FixedVector::assign refuses what does not fit and keeps the old contents") {
  FixedVector<int, 2> v;
  const int three[] = {1, 2, 3};
  REQUIRE(v.try_push_back(7));
  REQUIRE_FALSE(v.assign(three, three + 3));
  REQUIRE(v.size() == 1);
  REQUIRE(v[0] == 7);
}

TEST_CASE("RingBuffer push keeps the newest values in order, oldest first") {
  RingBuffer<double, 3> r;
  REQUIRE_FALSE(r.push(1));
  REQUIRE_FALSE(r.push(2));
  REQUIRE_FALSE(r.push(3));
  REQUIRE(r.push(4));  // drops 1
  REQUIRE(r.push(5));  // drops 2
  REQUIRE(r.size() == 3);
  REQUIRE(r[0] == 3);
  REQUIRE(r[1] == 4);
  REQUIRE(r[2] == 5);
  REQUIRE(oldest(r) == 3);
  REQUIRE(r.back() == 5);
}

TEST_CASE("RingBuffer try_push refuses when full; try_pop drains FIFO") {
  RingBuffer<int, 2> r;
  REQUIRE(r.try_push(1));
  REQUIRE(r.try_push(2));
  REQUIRE_FALSE(r.try_push(3));
  int out = 0;
  REQUIRE(r.try_pop(out));
  REQUIRE(out == 1);
  REQUIRE(r.try_push(3));  // wraps around
  REQUIRE(r[0] == 2);
  REQUIRE(r[1] == 3);
  REQUIRE(r.try_pop(out));
  REQUIRE(r.try_pop(out));
  REQUIRE(out == 3);
  REQUIRE_FALSE(r.try_pop(out));
  REQUIRE(r.empty());
}

TEST_CASE("Fixed containers never touch the heap") {
  erm::test::AllocationScope scope;
  FixedVector<double, 64> v;
  RingBuffer<double, 64> r;
  for (int i = 0; i < 1000; ++i) {
    (void)v.try_push_back(i);
    (void)r.push(i);
  }
  REQUIRE(scope.allocations() == 0);
}

TEST_CASE("Result carries a value or a status") {
  using erm::base::Result;
  using erm::base::Status;
  const Result<double> good = 2.5;
  const Result<double> bad = Status::not_finite;
  REQUIRE(good.ok());
  REQUIRE(good.value() == 2.5);
  REQUIRE_FALSE(bad.ok());
  REQUIRE(bad.status() == Status::not_finite);
  REQUIRE(bad.value_or(-1.0) == -1.0);
  REQUIRE(std::string(erm::base::to_string(Status::capacity_exceeded)) == "capacity_exceeded");
  REQUIRE(Result<int>(Status::jittered).ok());  // informational: the value may be used
}

TEST_CASE("CRC-32 matches the standard check value and composes incrementally") {
  const std::string check = "123456789";
  const auto bytes = std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size());
  REQUIRE(erm::base::crc32_update(0, bytes) == 0xCBF4'3926U);  // the catalogued CRC-32/ISO-HDLC check
  const std::uint32_t first = erm::base::crc32_update(0, bytes.first(4));
  REQUIRE(erm::base::crc32_update(first, bytes.subspan(4)) == 0xCBF4'3926U);
  REQUIRE(erm::base::crc32_update(0, {}) == 0U);
}
