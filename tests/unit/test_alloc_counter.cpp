// The allocation counter itself: positive controls prove that it counts, so that the
// zero-allocation assertions elsewhere mean something.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "tests/support/alloc_counter.hpp"

using erm::test::opaque;

TEST_CASE("operator new and delete are counted, in every form") {
  erm::test::AllocationScope scope;
  delete static_cast<int*>(opaque(new int(1)));
  delete[] static_cast<int*>(opaque(new int[4]));
  struct alignas(64) Wide {
    char bytes[64];
  };
  delete static_cast<Wide*>(opaque(new Wide));
  delete static_cast<int*>(opaque(new (std::nothrow) int(2)));
  REQUIRE(scope.allocations() == 4);
  REQUIRE(scope.deallocations() == 4);
}

TEST_CASE("standard containers are counted") {
  erm::test::AllocationScope scope;
  {
    std::vector<double> v(100);
    opaque(v.data());
    auto s = std::make_unique<std::string>(100, 'x');
    opaque(s.get());
  }
  REQUIRE(scope.allocations() >= 2);
  REQUIRE(scope.deallocations() == scope.allocations());
}

TEST_CASE("the C allocation functions are counted outside sanitizer builds") {
  if (!erm::test::counts_c_allocations()) {
    WARN("sanitizer build: malloc belongs to the sanitizer, only operator new is counted");
    return;
  }
  erm::test::AllocationScope scope;
  void* a = opaque(std::malloc(16));
  void* b = opaque(std::calloc(4, 8));
  a = opaque(std::realloc(a, 64));
  void* c = opaque(std::aligned_alloc(64, 128));
  void* d = nullptr;
  REQUIRE(posix_memalign(&d, 64, 32) == 0);
  char* e = static_cast<char*>(opaque(strdup("glibc calls our malloc")));
  std::free(a);
  std::free(b);
  std::free(c);
  std::free(opaque(d));
  std::free(e);
  REQUIRE(scope.allocations() == 6);
  REQUIRE(scope.deallocations() == 5);  // realloc moved `a`: one free for two allocations
}

TEST_CASE("a scope that allocates nothing reads zero") {
  erm::test::AllocationScope scope;
  volatile double x = 0.0;
  for (int i = 0; i < 100; ++i) x = x + 1.0;
  REQUIRE(scope.allocations() == 0);
  REQUIRE(scope.deallocations() == 0);
}
