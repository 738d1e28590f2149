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
#include <atomic>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif
#if defined(__linux__)
#include <sched.h>
#endif

namespace sphmix {

/// Loops with fewer iterations than this run on the calling thread: starting and joining a
/// loop on two threads costs about 1.2 µs with the team (3.6 µs with OpenMP regions),
/// more than a couple of hundred particles' neighbour sums gain from a second thread
/// (docs/performance.md, "Design choices that matter for speed").
inline constexpr index_t kParallelMin = 256;
/// The same for loops that do only a few operations per particle (copies, kicks, drifts).
inline constexpr index_t kParallelMinCheap = 16384;

/// CPUs this process may run on: its affinity mask on Linux (what taskset, a cgroup cpuset or a
/// batch scheduler's binding leaves it), else std::thread::hardware_concurrency(); at least 1.
/// Read once, at the first call: parallel_for consults the limit at every loop.
inline int available_cores() {
  static const int cores = [] {
#if defined(__linux__)
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
#endif
    const unsigned hw = std::thread::hardware_concurrency();
    return hw > 0 ? static_cast<int>(hw) : 1;
  }();
  return cores;
}

/// The most threads any sphmix loop runs on when oversubscription is asked for explicitly.
inline constexpr int kMaxThreads = 256;

/// Whether set_threads may start more threads than the process has cores. More threads than
/// cores only make every loop wait for a descheduled thread at its join, so the default refuses
/// them; tests of the thread team's logic on a small machine ask for them.
enum class Oversubscribe : bool { no, yes };

namespace detail {
// The thread limit set_threads(n, Oversubscribe::yes) raised; 0: available_cores().
inline std::atomic<int>& oversubscribed_limit() {
  static std::atomic<int> limit{0};
  return limit;
}
// Whether the governor picks each loop's thread count (up to max_threads()): until
// set_threads fixes a count, and after set_adaptive_threads.
inline std::atomic<bool>& adaptive_threads() {
  static std::atomic<bool> adaptive{true};
  return adaptive;
}
}  // namespace detail

/// The most threads parallel_for will use: available_cores(), unless set_threads raised it
/// with Oversubscribe::yes. OMP_NUM_THREADS and omp_set_num_threads above it are capped, so no
/// environment variable or library call can make sphmix start threads by the thousand.
inline int thread_limit() {
  const int raised = detail::oversubscribed_limit().load(std::memory_order_relaxed);
  return raised > 0 ? raised : available_cores();
}

/// Number of threads parallel_for will use: OpenMP's (OMP_NUM_THREADS, set_threads), at most
/// thread_limit().
inline int max_threads() {
#if defined(_OPENMP)
  return std::min(omp_get_max_threads(), thread_limit());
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
    const int threads = max_threads();
    if (threads > 1) {
#if defined(SPHMIX_OPENMP_REGIONS)
#pragma omp parallel for schedule(static) num_threads(threads)
      for (std::ptrdiff_t i = 0; i < count; ++i) {
        f(static_cast<index_t>(i));
      }
      return;
#else
      if (detail::adaptive_threads().load(std::memory_order_relaxed)) {
        if (detail::Team::instance().run_governed(n, f, threads)) return;
      } else if (detail::Team::instance().run(n, f, threads)) {
        return;
      }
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

/// Sets the number of threads for later parallel loops and returns the number set: n, capped
/// at available_cores() (or, with Oversubscribe::yes, at kMaxThreads), so that a mistyped count
/// cannot exhaust the machine's threads; compare the result with n to tell the user. Throws
/// std::invalid_argument for n < 1. Every loop then runs on that many threads (a fixed count,
/// as benchmarks want), until set_adaptive_threads. Without OpenMP nothing changes and 1 is
/// returned.
inline int set_threads(int n, Oversubscribe oversubscribe = Oversubscribe::no);

/// As set_threads(n), but n is the most threads a loop runs on: each loop runs on the count
/// that the team's governor measures to be fastest now, between 1 and n (parallel/governor.hpp;
/// results are the same for any count). This is the default, with n = OpenMP's count capped at
/// the cores, until set_threads is called: on a machine where other processes run, threads
/// that wait at every join for a descheduled one are dropped, and taken back when the
/// contention ends.
inline int set_adaptive_threads(int n) {
  const int used = set_threads(n);
  detail::adaptive_threads().store(true, std::memory_order_relaxed);
  return used;
}

inline int set_threads(int n, Oversubscribe oversubscribe) {
  if (n < 1) {
    throw std::invalid_argument("sphmix::set_threads: thread count " + std::to_string(n) +
                                " is outside the allowed range [1, " + std::to_string(available_cores()) + "]");
  }
#if defined(_OPENMP)
  const int limit = oversubscribe == Oversubscribe::yes ? kMaxThreads : available_cores();
  const int used = std::min(n, limit);
  detail::oversubscribed_limit().store(oversubscribe == Oversubscribe::yes ? used : 0, std::memory_order_relaxed);
  detail::adaptive_threads().store(false, std::memory_order_relaxed);
  omp_set_num_threads(used);
  return used;
#else
  (void)oversubscribe;
  detail::adaptive_threads().store(false, std::memory_order_relaxed);
  return 1;
#endif
}

}  // namespace sphmix
