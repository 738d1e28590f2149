#pragma once
/// \file
/// Parallel loops. With OpenMP enabled, iterations are split statically between threads;
/// without it they run in order. Every sphmix loop is a *gather*: iteration i writes only the
/// entries of particle i, summing its own neighbours in a fixed order, so results are
/// bit-for-bit identical for any thread count.

#include <sphmix/core/types.hpp>

#include <cstddef>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace sphmix {

/// Calls f(i) for i in [0, n), in parallel when OpenMP is on. f must only write state owned by i.
template <class F>
void parallel_for(index_t n, F&& f) {
  const auto count = static_cast<std::ptrdiff_t>(n);
#if defined(_OPENMP)
#pragma omp parallel for schedule(static)
#endif
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    f(static_cast<index_t>(i));
  }
}

/// Number of threads parallel_for will use.
inline int max_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the number of threads for later parallel loops (no effect without OpenMP).
inline void set_threads([[maybe_unused]] int n) {
#if defined(_OPENMP)
  omp_set_num_threads(n);
#endif
}

}  // namespace sphmix
