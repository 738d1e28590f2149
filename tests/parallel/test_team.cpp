// parallel_for's thread team (parallel/team.hpp): every index once, contiguous chunks with the
// caller's first, the split following the threads' speeds, exceptions carried to the caller,
// nested and concurrent calls run serially instead of deadlocking, and the team wakes after
// sleeping and follows set_threads.
// ctest runs it with OMP_WAIT_POLICY=passive (workers sleep after every loop); run by hand, the
// workers spin between loops first.
#include <sphmix/parallel/for_each.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <thread>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

using namespace sphmix;

namespace {
// Which thread ran each index, and how often each index ran.
struct Visits {
  std::vector<std::thread::id> by;
  std::vector<int> count;
};

Visits visit(index_t n) {
  Visits v{std::vector<std::thread::id>(n), std::vector<int>(n, 0)};
  parallel_for(n, [&](index_t i) {
    v.by[i] = std::this_thread::get_id();
    ++v.count[i];
  });
  return v;
}

// The threads in order of the indices they ran, each once if the chunks are contiguous.
std::vector<std::thread::id> runs(const Visits& v) {
  std::vector<std::thread::id> out;
  for (const auto& id : v.by)
    if (out.empty() || out.back() != id) out.push_back(id);
  return out;
}
}  // namespace

TEST_CASE("parallel_for visits every index once, in contiguous chunks on the current split", "[parallel]") {
  for (const int threads : {1, 2, 3}) {
    set_threads(threads, Oversubscribe::yes);
    const int used = max_threads();  // 1 without OpenMP
    for (const index_t n : {index_t(0), index_t(1), kParallelMin - 1, kParallelMin, index_t(1000), index_t(100003)}) {
      CAPTURE(threads, n);
      (void)visit(n);  // the team resized to `threads`, if it had to be
      const index_t share0 = detail::Team::instance().share(0);
      const Visits v = visit(n);
      for (const int c : v.count) REQUIRE(c == 1);
      if (n == 0) continue;
      const std::vector<std::thread::id> order = runs(v);
      // One run per thread (no thread comes back), the caller's first.
      std::map<std::thread::id, int> seen;
      for (const auto& id : order) REQUIRE(++seen[id] == 1);
      CHECK(order.front() == std::this_thread::get_id());
      if (n < kParallelMin || used == 1) {
        CHECK(order.size() == 1);
      } else {
        CHECK(order.size() == static_cast<std::size_t>(used));
        // The caller's chunk is its share of the split the loop ran with.
        index_t first = 0;
        while (first < n && v.by[first] == order.front()) ++first;
        CHECK(first == n * share0 / detail::Team::kShareUnit);
      }
    }
  }
  set_threads(2, Oversubscribe::yes);
}

TEST_CASE("An exception in a loop body reaches the caller, and the team still works", "[parallel]") {
  set_threads(2, Oversubscribe::yes);
  const index_t n = 4096;
  // Thrown in the last chunk (a worker's when there are two threads).
  CHECK_THROWS_WITH(parallel_for(n,
                                 [&](index_t i) {
                                   if (i == n - 1) throw std::runtime_error("particle 4095 is NaN");
                                 }),
                    "particle 4095 is NaN");
  // Thrown in the caller's chunk.
  CHECK_THROWS_AS(parallel_for(n,
                               [&](index_t i) {
                                 if (i == 0) throw std::invalid_argument("first");
                               }),
                  std::invalid_argument);
  const Visits v = visit(n);
  for (const int c : v.count) REQUIRE(c == 1);
}

TEST_CASE("Nested and concurrent parallel_for run serially instead of deadlocking", "[parallel]") {
  set_threads(2, Oversubscribe::yes);
  const index_t n = 1024;
  // A loop body that runs a loop: the inner loop runs whole on the thread of the outer index.
  std::vector<int> inner_total(n, 0);
  std::vector<char> inner_on_one_thread(n, 0);
  parallel_for(n, [&](index_t i) {
    if (i % 128 != 0) return;
    std::vector<std::thread::id> by(n);
    int total = 0;
    parallel_for(n, [&](index_t k) {
      by[k] = std::this_thread::get_id();
      total += 1;
    });
    inner_total[i] = total;
    bool same = true;
    for (const auto& id : by) same = same && id == std::this_thread::get_id();
    inner_on_one_thread[i] = same ? 1 : 0;
  });
  for (index_t i = 0; i < n; i += 128) {
    CHECK(inner_total[i] == static_cast<int>(n));
    CHECK(inner_on_one_thread[i] == 1);
  }

  // Two threads of the program calling at once: both loops complete with every index once.
  std::vector<int> a(200000, 0), b(200000, 0);
  std::thread other([&] {
    for (int r = 0; r < 20; ++r) parallel_for(b.size(), [&](index_t i) { ++b[i]; });
  });
  for (int r = 0; r < 20; ++r) parallel_for(a.size(), [&](index_t i) { ++a[i]; });
  other.join();
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE(a[i] == 20);
    REQUIRE(b[i] == 20);
  }
}

TEST_CASE("The team wakes after sleeping and follows set_threads", "[parallel]") {
  set_threads(2, Oversubscribe::yes);
  (void)visit(10000);
  // Long enough for the workers to stop spinning and sleep.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const Visits v = visit(10000);
  for (const int c : v.count) REQUIRE(c == 1);
  CHECK(runs(v).size() == static_cast<std::size_t>(max_threads()));
  set_threads(3, Oversubscribe::yes);
  CHECK(runs(visit(10000)).size() == static_cast<std::size_t>(max_threads()));
  set_threads(1);
  CHECK(runs(visit(10000)).size() == 1);
  set_threads(2, Oversubscribe::yes);
  CHECK(runs(visit(10000)).size() == static_cast<std::size_t>(max_threads()));
}

TEST_CASE("rebalance moves the split half way to the one at which the threads finish together", "[parallel]") {
  using detail::Team;
  const std::uint32_t unit = Team::kShareUnit;  // 4096
  std::vector<std::uint32_t> cut = {0, unit / 2, unit};
  // Equal busy times: the split is already balanced, and stays.
  Team::rebalance(cut, {1.0, 1.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 2048, unit});
  // The caller took 3 times as long for the same share: speeds 2048/3 and 2048, the balanced
  // caller share 4096 (1/3) / (1/3 + 1) = 1024, half way from 2048: 1536.
  Team::rebalance(cut, {3.0, 1.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1536, unit});
  // Busy times that match the new shares' speeds (1536 and 2560 indices in the same time) are
  // balanced: no change.
  Team::rebalance(cut, {2.0, 2.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1536, unit});
  // A thread that is not measured (busy 0) leaves the split alone.
  Team::rebalance(cut, {0.0, 5.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1536, unit});
  // A caller 100 times slower: the balanced share is 4096 · 20.48 / 2068.48 = 40.6, half way
  // from 2048 is 1044.3; the next window (speeds 10.44 and 3052) wants 529, below the limit
  // of half the even share, 1024.
  cut = {0, unit / 2, unit};
  Team::rebalance(cut, {100.0, 1.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1044, unit});
  Team::rebalance(cut, {100.0, 1.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1024, unit});
  // The other way: 4096 · 2048 / 2068.48 = 4055.4, half way from 2048 is 3051.7; then the limit
  // 3072.
  cut = {0, unit / 2, unit};
  Team::rebalance(cut, {1.0, 100.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 3052, unit});
  Team::rebalance(cut, {1.0, 100.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 3072, unit});
  // Three threads from the even split {0, 1365, 2730, 4096}, the last twice as slow: speeds
  // 1365, 1365 and 683, balanced shares 4096 · 1365 / 3413 = 1638.2 for the first two, half
  // way from 1365: 1501.6 → 1502 each; the last takes the rest, 1092.
  cut = {0, 1365, 2730, unit};
  Team::rebalance(cut, {1.0, 1.0, 2.0});
  CHECK(cut == std::vector<std::uint32_t>{0, 1502, 3004, unit});
  // Three threads, the last 100 times slower, window after window: its share is limited like
  // the others' (its wanted share falls towards 0; limited to 682.7 = half the even share, the
  // shares are scaled to fill the loop), so it never reaches 0 and stays above a third of the
  // even share (455).
  cut = {0, 1365, 2730, unit};
  for (int w = 0; w < 20; ++w) {
    Team::rebalance(cut, {1.0, 1.0, 100.0});
    REQUIRE(cut[1] <= cut[2]);
    REQUIRE(unit - cut[2] >= unit / 9);
  }
  CHECK(unit - cut[2] < 700u);  // it did move down from 1366
}

namespace {
// A loop of n indices in which those below n/2 cost `slow_over_fast` times as much as the
// others; run `loops` times.
void lopsided(index_t n, int slow_over_fast, int loops) {
  std::vector<double> out(n, 0.0);
  for (int r = 0; r < loops; ++r) {
    parallel_for(n, [&](index_t i) {
      double x = double(i);
      for (int k = 0; k < (i < n / 2 ? slow_over_fast : 1) * 4; ++k) x = std::sqrt(x + 1.0);
      out[i] = x;
    });
  }
  // Every index ran: out[i] is i after 4 (or more) steps of x ← √(x + 1), not 0.
  for (const double x : out) REQUIRE(x > 1.0);
}
}  // namespace

TEST_CASE("The team's split moves with the threads' busy times, and every index still runs once", "[parallel]") {
  set_threads(2, Oversubscribe::yes);
  if (max_threads() < 2) return;  // serial build
  auto& team = detail::Team::instance();
  const auto unit = detail::Team::kShareUnit;
  // A fresh team starts even (rebuilt here: to three threads and back).
  set_threads(3, Oversubscribe::yes);
  (void)visit(1000);
  set_threads(2, Oversubscribe::yes);
  (void)visit(1000);
  CHECK(team.share(0) == unit / 2);
  // The caller's half of the indices costs 8 times the other's. On a quiet machine the split
  // goes to the balanced 9/32 of the indices for the caller (threads busy for 8c and
  // 8(1/2 − c) + 1/2); measured 1154–1183 of 4096 (9/32 is 1152). Under ctest's parallel
  // runs another process may hold either core, so where it goes is not asserted; that it
  // stays within the limits, and that every index still runs, are. (Chunks on a moved split
  // are checked below, on one set by hand.)
  lopsided(2048, 8, 10 * detail::Team::kBalanceLoops);
  CAPTURE(team.share(0));
  CHECK(team.share(0) >= unit / 4);
  CHECK(team.share(0) <= unit * 3 / 4);
  CHECK(team.share(0) + team.share(1) == unit);
  // On a split set by hand: the caller runs the first quarter of a loop, the worker the rest,
  // every index once.
  team.set_split({0, unit / 4, unit});
  const index_t n = 100003;
  const Visits v = visit(n);
  for (const int c : v.count) REQUIRE(c == 1);
  const std::vector<std::thread::id> order = runs(v);
  REQUIRE(order.size() == 2);
  CHECK(order.front() == std::this_thread::get_id());
  index_t first = 0;
  while (first < n && v.by[first] == order.front()) ++first;
  CHECK(first == n / 4);
  // A loop over two chunks (as parallel_max's and the cell list's) keeps the even split, one
  // chunk each, and does not move the split.
  team.set_split({0, unit / 4, unit});
  std::vector<std::thread::id> chunk_by(2);
  parallel_for(
      2, [&](index_t c) { chunk_by[c] = std::this_thread::get_id(); }, 2);
  CHECK(chunk_by[0] == std::this_thread::get_id());
  CHECK(chunk_by[1] != std::this_thread::get_id());
  CHECK(team.share(0) == unit / 4);
  CHECK_THROWS_AS(team.set_split({0, unit}), std::invalid_argument);
  CHECK_THROWS_AS(team.set_split({0, unit / 2, unit / 4}), std::invalid_argument);
  // Rebuilding the team starts it even again.
  set_threads(3, Oversubscribe::yes);
  (void)visit(1000);
  set_threads(2, Oversubscribe::yes);
  (void)visit(1000);
  CHECK(team.share(0) == unit / 2);
}

TEST_CASE("An absurd thread count is capped at the process's cores, by set_threads and by OpenMP's setting",
          "[parallel]") {
  const int cores = available_cores();
  REQUIRE(cores >= 1);
  // A mistyped count (100000 for 10) must not start threads until the process limit is hit.
#if defined(_OPENMP)
  CHECK(set_threads(100000) == cores);
#else
  CHECK(set_threads(100000) == 1);
#endif
  CHECK(max_threads() <= cores);
  CHECK(thread_limit() == cores);
  CHECK_THROWS_WITH(set_threads(0), Catch::Matchers::Contains("thread count 0 is outside the allowed range [1, "));
  CHECK_THROWS_AS(set_threads(-4), std::invalid_argument);
#if defined(_OPENMP)
  // OMP_NUM_THREADS (or omp_set_num_threads by another part of a program) above the cores is
  // capped too: a loop then runs on at most `cores` threads.
  omp_set_num_threads(100000);
  CHECK(max_threads() == cores);
  const Visits v = visit(100003);
  for (const int c : v.count) REQUIRE(c == 1);
  CHECK(runs(v).size() <= static_cast<std::size_t>(cores));
  // Asked for explicitly, more threads than cores are allowed, up to kMaxThreads.
  CHECK(set_threads(cores + 1, Oversubscribe::yes) == cores + 1);
  CHECK(max_threads() == cores + 1);
  CHECK(set_threads(100000, Oversubscribe::yes) == kMaxThreads);
  // And a later plain call lowers the limit to the cores again.
  CHECK(set_threads(100000) == cores);
  CHECK(thread_limit() == cores);
#endif
  set_threads(1);
}
