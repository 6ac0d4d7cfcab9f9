#pragma once
/// @file
/// Access to the allocation counters of the uvms_noalloc_tests binary from any of its
/// noalloc_test_*.cpp files (STYLE.md section 8, item 6).
///
/// The counters, the counting replacements of the global operator new/delete and the
/// redefinition of eigen_assert are DEFINED once, in noalloc_test_simulator.cpp (namespace
/// uvms_noalloc). This header only declares those counters `extern`, and redefines eigen_assert
/// with the same effect (count the failure in uvms_noalloc::g_eigen_asserts and remember the
/// expression), so that Eigen's runtime malloc guard (EIGEN_RUNTIME_NO_MALLOC), which reports
/// through eigen_assert, also works under NDEBUG in the including translation unit.
///
/// Include it FIRST, before any Eigen header (an #error says so otherwise). Use
/// count_allocations(f) to run f with both guards armed, expect_no_allocation(what, f) to test it.

#if defined(EIGEN_CORE_H)
#error "support/alloc_counter.hpp must be included before any Eigen header"
#endif
#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC  // CMake defines it for the no-allocation binary
#endif

#include <atomic>

namespace uvms_noalloc {
extern std::atomic<bool> g_armed;               // count only while a guard is armed
extern std::atomic<long> g_news;                // operator new / new[] calls while armed
extern std::atomic<long> g_deletes;             // operator delete / delete[] calls while armed
extern std::atomic<long> g_eigen_asserts;       // failed eigen_assert (forbidden malloc) calls
extern std::atomic<const char*> g_last_assert;  // the expression of the last failed one
}  // namespace uvms_noalloc

#ifndef eigen_assert
#define eigen_assert(x)                                                        \
  do {                                                                         \
    if (!(x)) {                                                                \
      ::uvms_noalloc::g_eigen_asserts.fetch_add(1, std::memory_order_relaxed); \
      ::uvms_noalloc::g_last_assert.store(#x, std::memory_order_relaxed);      \
    }                                                                          \
  } while (false)
#endif

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>

namespace uvms::test {

/// What the guards saw while armed.
struct AllocCounts {
  long news = 0;           ///< operator new calls (std containers, strings, ...)
  long deletes = 0;        ///< operator delete calls
  long eigen_mallocs = 0;  ///< Eigen heap allocations (failed malloc guard)
};

/// Runs f() with the counting operator new and Eigen's malloc guard armed; returns the counts.
/// Not reentrant; do not use GoogleTest assertions inside f (they allocate).
template <typename F>
AllocCounts count_allocations(F&& f) {
  using namespace uvms_noalloc;
  g_news = 0;
  g_deletes = 0;
  g_eigen_asserts = 0;
  g_last_assert = "";
  Eigen::internal::set_is_malloc_allowed(false);
  g_armed = true;
  f();
  g_armed = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return AllocCounts{g_news.load(), g_deletes.load(), g_eigen_asserts.load()};
}

/// The expression of the last failed eigen_assert while armed ("" if none).
inline const char* last_eigen_assert() noexcept { return uvms_noalloc::g_last_assert.load(); }

/// GoogleTest expectations that f() allocated nothing (operator new, delete, Eigen's malloc),
/// each failure naming `what`.
template <typename F>
void expect_no_allocation(const std::string& what, F&& f) {
  const AllocCounts c = count_allocations(f);
  EXPECT_EQ(c.news, 0) << what << ": operator new called";
  EXPECT_EQ(c.deletes, 0) << what << ": operator delete called";
  EXPECT_EQ(c.eigen_mallocs, 0) << what << ": Eigen allocated (" << last_eigen_assert() << ")";
}

}  // namespace uvms::test
