#pragma once
/// \file
/// A persistent team of worker threads for parallel_for, cheaper to start and join than an
/// OpenMP parallel region.
///
/// Why: a two-phase step runs some 40 parallel loops, and at the paper's 800 particles per
/// phase each one is only 10–30 µs of work. On this project's 2-core machine, libgomp took
/// 3.6–3.7 µs to start and join a region (two regions per iteration of a 1000-element loop,
/// against one region running both loops: 7.3 µs against 5.3 µs), so opening and closing
/// regions was some 15 % of a two-thread step. Here a start is one store that the spinning
/// workers see, and a join is one flag per worker that the caller spins on: 1.1–1.2 µs for
/// both on two threads (bench_core BM_loop_start_join; docs/performance.md, "Design choices
/// that matter for speed", which also gives the cache-line layout's share of it).
///
/// How: the calling thread publishes the loop (a type-erased chunk function and its range),
/// bumps an epoch counter and runs the first chunk itself; each worker runs its own
/// contiguous chunk and then stores the epoch in its done flag. Every sphmix loop is a gather,
/// so results are bit-identical for any number of threads and any split. The split starts
/// even, n t / T as OpenMP's schedule(static), and every 256 loops moves towards the threads'
/// measured speeds (rebalance()), so that a core the host slows down gets less to do. It
/// moves slowly, so a particle stays on one thread from loop to loop, and its data in that
/// core's cache; SPHMIX_TEAM_SPLIT=even keeps it even. (Loops over a few chunks, fewer than
/// kEvenBelow iterations, always split evenly.) Idle workers spin for a while (the gaps
/// between a step's loops are a few microseconds) and then sleep on the epoch (C++20 atomic
/// wait), so a program that stops stepping, or does serial work for long, does not keep a
/// core busy; with OMP_WAIT_POLICY=passive they sleep at once.
///
/// Thread count: OpenMP's (omp_get_max_threads(), so OMP_NUM_THREADS and set_threads still
/// decide it); the team is rebuilt when it changes. One caller at a time: a parallel_for
/// called while another thread holds the team, from inside a team loop, or inside an OpenMP
/// parallel region runs serially on its caller. An exception thrown by a loop body on any
/// thread is rethrown on the caller once every thread has finished its chunk (the first one
/// thrown; the others are dropped).

#include <sphmix/core/types.hpp>
#include <sphmix/parallel/governor.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sphmix::detail {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

class Team {
 public:
  using Clock = std::chrono::steady_clock;
  /// Shares of a loop are multiples of 1/kShareUnit.
  static constexpr std::uint32_t kShareUnit = 1u << 12;
  /// Loops between two adjustments of the split.
  static constexpr int kBalanceLoops = 256;
  /// Loops of fewer iterations keep the even split and stay out of the balance: they are
  /// loops over a few chunks (parallel_max's, the cell list's), one per thread, and a moved
  /// split would give one thread two of them and the other none.
  static constexpr index_t kEvenBelow = 64;

  /// The process's team (created on first use, joined at exit).
  static Team& instance() {
    static Team team;
    return team;
  }

  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() { resize(1); }

  /// Runs f(i) for i in [0, n) on `threads` threads (the caller and threads − 1 workers).
  /// Returns false, having run nothing, if the team is in use (another caller, or a loop
  /// body of this one): the caller then runs the loop itself.
  template <class F>
  bool run(index_t n, F& f, int threads) {
    if (in_team_loop()) return false;
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock()) return false;
    run_locked(n, f, threads);
    return true;
  }

  /// As run(), on the number of threads (at most max_threads) that the governor finds fastest
  /// now (parallel/governor.hpp); on one thread the caller runs the loop itself, with no
  /// worker woken.
  template <class F>
  bool run_governed(index_t n, F& f, int max_threads) {
    if (in_team_loop()) return false;
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock()) return false;
    const int threads = governor_.threads(max_threads);
    const Clock::time_point t0 = Clock::now();
    if (threads > 1) {
      run_locked(n, f, threads);
    } else {
      // Marked as a team loop, so that a parallel_for inside f runs serially instead of
      // trying the mutex this thread holds.
      struct Mark {
        Mark() { in_team_loop() = true; }
        ~Mark() { in_team_loop() = false; }
        Mark(const Mark&) = delete;
        Mark& operator=(const Mark&) = delete;
      } mark;
      for (index_t i = 0; i < n; ++i) f(i);
    }
    governor_.record(std::chrono::duration<double>(Clock::now() - t0).count());
    return true;
  }

  /// The governor's state (for tests and benchmarks; not while a loop runs).
  [[nodiscard]] const ThreadGovernor& governor() const { return governor_; }

  /// Thread t's share of the next loop, out of kShareUnit (for tests and benchmarks; not while
  /// a loop runs).
  [[nodiscard]] std::uint32_t share(int t) const {
    return t < 0 || t >= size_ ? 0u : cut_[std::size_t(t) + 1] - cut_[std::size_t(t)];
  }

 private:
  // run()'s body, with the team's mutex held.
  template <class F>
  void run_locked(index_t n, F& f, int threads) {
    if (threads != size_) resize(threads);
    chunk_ = [](void* ctx, index_t begin, index_t end) {
      F& body = *static_cast<F*>(ctx);
      for (index_t i = begin; i < end; ++i) body(i);
    };
    ctx_ = const_cast<void*>(static_cast<const void*>(std::addressof(f)));
    n_ = n;
    even_ = n < kEvenBelow;
    cut_data_ = cut_.data();
    error_ = nullptr;
    start_ = Clock::now();
    // seq_cst store, then the sleepers count: pairs with the worker's seq_cst increment before
    // it waits, so either it sees the new epoch or this sees it asleep (and wakes it).
    const std::uint32_t epoch = epoch_.fetch_add(1, std::memory_order_seq_cst) + 1;
    if (sleepers_.load(std::memory_order_seq_cst) > 0) epoch_.notify_all();
    const Clock::rep busy = work(0);
    for (const Done& d : done_)
      while (d.epoch.load(std::memory_order_acquire) != epoch) cpu_relax();
    if (!even_) balance(busy);
    if (error_) std::rethrow_exception(error_);
  }

 public:

  /// Sets the split (for tests and benchmarks; not while a loop runs): thread t runs
  /// [n cut[t] / kShareUnit, n cut[t + 1] / kShareUnit) of the next loops, until the next
  /// rebalance or rebuild. cut must have one entry more than the team has threads, start at 0,
  /// end at kShareUnit and not decrease.
  void set_split(const std::vector<std::uint32_t>& cut) {
    bool ok = cut.size() == std::size_t(size_) + 1 && cut.front() == 0 && cut.back() == kShareUnit;
    for (std::size_t t = 1; ok && t < cut.size(); ++t) ok = cut[t - 1] <= cut[t];
    if (!ok)
      throw std::invalid_argument("sphmix::detail::Team::set_split: not a split of a loop between the team's threads");
    cut_ = cut;
  }

  /// The split after a window in which thread t, running the share cut[t + 1] − cut[t] of
  /// every loop, was busy for busy[t] in all: the split at which all would have finished
  /// together gives each thread a share proportional to its speed share_t / busy_t, and the
  /// new split goes half way there from the old one, so that one noisy window moves it only
  /// half as far. Each share is limited to [1/2, 3/2] of the even one, and the shares are then
  /// scaled to fill the loop, on the kShareUnit grid. Unchanged unless every thread was
  /// measured busy.
  static void rebalance(std::vector<std::uint32_t>& cut, const std::vector<double>& busy) {
    const std::size_t threads = busy.size();
    std::vector<double> old_share(threads), speed(threads, 0.0);
    double total = 0;
    for (std::size_t t = 0; t < threads; ++t) {
      if (!(busy[t] > 0)) return;
      old_share[t] = double(cut[t + 1] - cut[t]);
      speed[t] = old_share[t] / busy[t];
      total += speed[t];
    }
    // Every share limited, then all scaled to fill the loop: with three or more threads the
    // last one's share is limited too, and no thread's share can reach 0 (from which its
    // speed could never be measured again); the scaling keeps each above a third of the even
    // share.
    const double even = double(kShareUnit) / double(threads);
    std::vector<double> share(threads);
    double sum = 0;
    for (std::size_t t = 0; t < threads; ++t) {
      const double wanted = 0.5 * (old_share[t] + double(kShareUnit) * speed[t] / total);
      share[t] = std::min(1.5 * even, std::max(0.5 * even, wanted));
      sum += share[t];
    }
    std::uint32_t at = 0;
    for (std::size_t t = 0; t + 1 < threads; ++t) {
      at = std::min<std::uint32_t>(kShareUnit, at + std::uint32_t(share[t] * double(kShareUnit) / sum + 0.5));
      cut[t + 1] = at;
    }
  }

 private:
  Team() = default;

  // Spins of an idle worker before it sleeps: some 10⁴ pause instructions, a fraction of a
  // millisecond, longer than the gaps between a step's loops and far shorter than a
  // program's serial phases (output, set-up). OMP_WAIT_POLICY=passive (as OpenMP reads it,
  // case-insensitive) makes idle workers sleep at once: every loop then pays a wake-up, which
  // is what passive asks for when other programs want the cores (ctest runs two at a time).
  static constexpr int kSpins = 1 << 14;

  static int spin_budget() {
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    if (policy == nullptr) return kSpins;
    const std::string_view want = "passive";
    std::string_view got(policy);
    if (got.size() != want.size()) return kSpins;
    for (std::size_t k = 0; k < want.size(); ++k)
      if (std::tolower(static_cast<unsigned char>(got[k])) != want[k]) return kSpins;
    return 0;
  }

  // SPHMIX_TEAM_SPLIT=even keeps the split at n t / T (for measuring what balancing gains).
  static bool adaptive_split() {
    const char* split = std::getenv("SPHMIX_TEAM_SPLIT");
    return split == nullptr || std::string_view(split) != "even";
  }

  static bool& in_team_loop() {
    thread_local bool flag = false;
    return flag;
  }

  // Runs thread t's chunk; returns the time from the loop's start to the chunk's end (a
  // worker's includes the time it took to see the start).
  Clock::rep work(int t) {
    const auto size = static_cast<index_t>(size_);
    const index_t begin = even_ ? n_ * static_cast<index_t>(t) / size : n_ * cut_data_[t] / kShareUnit;
    const index_t end = even_ ? n_ * static_cast<index_t>(t + 1) / size : n_ * cut_data_[t + 1] / kShareUnit;
    in_team_loop() = true;
    try {
      chunk_(ctx_, begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> guard(error_mutex_);
      if (!error_) error_ = std::current_exception();
    }
    in_team_loop() = false;
    return (Clock::now() - start_).count();
  }

  // Adds the loop just joined to each thread's running total of busy time and, every
  // kBalanceLoops loops, moves the split (rebalance). On this project's VM the two vCPUs'
  // speeds drift apart by 20–30 % for minutes at a time (the host's load), and with an even
  // split the faster thread waited for the slower one at every join (docs/performance.md,
  // "Design choices that matter for speed").
  void balance(Clock::rep caller_busy) {
    if (size_ < 2 || !adaptive_) return;
    busy_sum_[0] += double(caller_busy);
    for (std::size_t t = 1; t < std::size_t(size_); ++t)
      busy_sum_[t] += double(done_[t - 1].busy.load(std::memory_order_relaxed));
    if (++loops_ < kBalanceLoops) return;
    loops_ = 0;
    rebalance(cut_, busy_sum_);
    std::fill(busy_sum_.begin(), busy_sum_.end(), 0.0);
  }

  void worker(int t, std::uint32_t seen) {
    const int spins = spin_budget();
    // done_ is not reallocated while the workers live (resize joins them first).
    Done& done = done_[static_cast<std::size_t>(t - 1)];
    for (;;) {
      std::uint32_t e = epoch_.load(std::memory_order_acquire);
      for (int spin = 0; e == seen; e = epoch_.load(std::memory_order_acquire)) {
        if (++spin < spins) {
          cpu_relax();
        } else {
          sleepers_.fetch_add(1, std::memory_order_seq_cst);
          epoch_.wait(seen, std::memory_order_seq_cst);
          sleepers_.fetch_sub(1, std::memory_order_relaxed);
          spin = 0;
        }
      }
      seen = e;
      if (stop_) return;
      done.busy.store(work(t), std::memory_order_relaxed);
      done.epoch.store(e, std::memory_order_release);
    }
  }

  // Joins the workers and starts threads − 1 new ones (none for threads ≤ 1).
  void resize(int threads) {
    if (!workers_.empty()) {
      stop_ = true;
      epoch_.fetch_add(1, std::memory_order_seq_cst);
      epoch_.notify_all();
      for (std::thread& w : workers_) w.join();
      workers_.clear();
      stop_ = false;
    }
    size_ = threads < 1 ? 1 : threads;
    const std::uint32_t now = epoch_.load(std::memory_order_relaxed);
    done_ = std::vector<Done>(static_cast<std::size_t>(size_ - 1));
    for (Done& d : done_) d.epoch.store(now, std::memory_order_relaxed);
    // The even split n t / T to start with.
    cut_.assign(std::size_t(size_) + 1, 0);
    for (std::size_t t = 0; t <= std::size_t(size_); ++t)
      cut_[t] = std::uint32_t(std::uint64_t(kShareUnit) * t / std::uint64_t(size_));
    busy_sum_.assign(std::size_t(size_), 0.0);
    loops_ = 0;
    for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t, now] { worker(t, now); });
  }

  std::mutex busy_;
  ThreadGovernor governor_;
  // The split: thread t runs [n cut_[t] / kShareUnit, n cut_[t + 1] / kShareUnit) of a loop.
  std::vector<std::uint32_t> cut_{0u, kShareUnit};
  std::vector<double> busy_sum_;  // each thread's busy time in the current window
  int loops_ = 0;
  bool adaptive_ = adaptive_split();
  std::vector<std::thread> workers_;
  std::exception_ptr error_;
  std::mutex error_mutex_;
  // Everything a worker reads to run a loop, written by the caller before the epoch's release
  // and read by the workers after its acquire, shares the epoch's cache line, and nothing the
  // caller writes at every loop (the mutex, the balance's counters) is on it: a worker that
  // sees the new epoch has the loop too, one line transfer. (With the team's size on the line
  // of the balance's loop counter and the split's pointer beside the mutex, both written by
  // the caller at every loop, each start moved two more lines between the cores:
  // BM_loop_start_join/team/threads:2 took a median 1.60 µs against 1.18 µs with this
  // layout, alternated; docs/performance.md, "Design choices that matter for speed".)
  alignas(64) std::atomic<std::uint32_t> epoch_{0};
  bool stop_ = false;
  bool even_ = false;  // this loop runs on the even split (n_ < kEvenBelow)
  int size_ = 1;
  void (*chunk_)(void*, index_t, index_t) = nullptr;
  void* ctx_ = nullptr;
  index_t n_ = 0;
  Clock::time_point start_{};
  const std::uint32_t* cut_data_ = nullptr;  // cut_.data()
  // The last epoch each worker finished, and how long from the loop's start it took, one cache
  // line each: a worker's stores and the caller's loads are the only traffic on it (the busy
  // time is stored before the epoch's release and loaded after its acquire).
  struct alignas(64) Done {
    std::atomic<std::uint32_t> epoch{0};
    std::atomic<Clock::rep> busy{0};
  };
  alignas(64) std::vector<Done> done_;
  alignas(64) std::atomic<int> sleepers_{0};
};

}  // namespace sphmix::detail
