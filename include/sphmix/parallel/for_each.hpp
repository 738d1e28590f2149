#pragma once
/// \file
/// Parallel loops. With OpenMP enabled, iterations are split in contiguous chunks between
/// omp_get_max_threads() threads of a persistent team (parallel/team.hpp; cheaper to start and
/// join than an OpenMP region, it carries a loop body's exception to the caller, and it sizes
/// the chunks to the threads' measured speeds), or of OpenMP regions (schedule(static)) if
/// SPHMIX_OPENMP_REGIONS is defined; without OpenMP they run in order.
/// Every sphmix loop is a *gather*: iteration i writes only the entries of particle i,
/// summing its own neighbours in a fixed order, so results are bit-for-bit identical for any
/// thread count and any split (and whether a loop runs serially or not).

#include <sphmix/core/types.hpp>
#include <sphmix/parallel/team.hpp>

#include <algorithm>
#include <cstddef>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace sphmix {

/// Loops with fewer iterations than this run on the calling thread: starting and joining a
/// loop on two threads costs about 1.2 µs with the team (3.6 µs with OpenMP regions),
/// more than a couple of hundred particles' neighbour sums gain from a second thread
/// (docs/performance.md, "Design choices that matter for speed").
inline constexpr index_t kParallelMin = 256;
/// The same for loops that do only a few operations per particle (copies, kicks, drifts).
inline constexpr index_t kParallelMinCheap = 16384;

/// Number of threads parallel_for will use.
inline int max_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Calls f(i) for i in [0, n), in parallel when OpenMP is on and n ≥ `min_parallel`.
/// f must only write state owned by i.
template <class F>
void parallel_for(index_t n, F&& f, index_t min_parallel = kParallelMin) {
  const auto count = static_cast<std::ptrdiff_t>(n);
#if defined(_OPENMP)
  if (n >= min_parallel && !omp_in_parallel()) {
    const int threads = omp_get_max_threads();
    if (threads > 1) {
#if defined(SPHMIX_OPENMP_REGIONS)
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        f(static_cast<index_t>(i));
      }
      return;
#else
      if (detail::Team::instance().run(n, f, threads)) return;
#endif
    }
  }
#else
  (void)min_parallel;
#endif
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    f(static_cast<index_t>(i));
  }
}

/// to ← the n values from `from` on (to resized to n), in parallel for large n: the
/// per-step copies of a two-phase step (states at t_n, rates kept for the trapezoidal rule)
/// are several megabytes at 10⁵ particles, and serial they capped the two-thread speed-up.
template <class It, class V>
void parallel_copy(It from, index_t n, V& to) {
  to.resize(n);
  parallel_for(
      n, [&](index_t i) { to[i] = from[static_cast<std::ptrdiff_t>(i)]; }, kParallelMinCheap);
}

/// to ← n copies of value (to resized to n), in parallel for large n.
template <class V>
void parallel_fill(V& to, index_t n, const typename V::value_type& value) {
  to.resize(n);
  parallel_for(
      n, [&](index_t i) { to[i] = value; }, kParallelMinCheap);
}

/// max(init, f(0), …, f(n − 1)) with std::max, NaN values of f ignored as std::max(acc, NaN)
/// ignores them: the result is the largest non-NaN value, whatever the thread count.
template <class T, class F>
T parallel_max(index_t n, T init, F&& f) {
  const index_t chunks =
      std::max<index_t>(1, std::min<index_t>(static_cast<index_t>(max_threads()), n / kParallelMinCheap));
  std::vector<T> part(chunks, init);
  parallel_for(
      chunks,
      [&](index_t c) {
        T acc = init;
        for (index_t i = n * c / chunks; i < n * (c + 1) / chunks; ++i) acc = std::max(acc, T(f(i)));
        part[c] = acc;
      },
      2);
  T out = init;
  for (const T& v : part) out = std::max(out, v);
  return out;
}

/// Particles per thread below which another thread costs more than it gains. A step runs
/// some 40 parallel loops. With an OpenMP region per loop (3.6–4.1 µs to start and join on
/// this 2-core machine) two threads ran the paper's 1 600 particles slower than one; with the
/// thread team two threads run the paper case 1.15–1.4× faster than one, and the
/// 2 × 512-particle layer 1.07–1.4× (docs/performance.md, "Design choices that matter for
/// speed"). Below kParallelMin particles per phase the loops run serially anyway.
inline constexpr index_t kParticlesPerThread = 500;

/// Threads worth using for `particles` particles: one per `per_thread`, at least one, at most
/// what OpenMP would use now (so OMP_NUM_THREADS still caps it).
[[nodiscard]] inline int threads_for(index_t particles, index_t per_thread = kParticlesPerThread) {
  const index_t wanted = std::max<index_t>(1, particles / std::max<index_t>(1, per_thread));
  return static_cast<int>(std::min<index_t>(wanted, static_cast<index_t>(max_threads())));
}

/// Sets the number of threads for later parallel loops (no effect without OpenMP).
inline void set_threads([[maybe_unused]] int n) {
#if defined(_OPENMP)
  omp_set_num_threads(n);
#endif
}

}  // namespace sphmix
