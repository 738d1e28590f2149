// parallel_for's thread team (parallel/team.hpp): every index once, static contiguous chunks
// with the caller's first, exceptions carried to the caller, nested and concurrent calls run
// serially instead of deadlocking, and the team wakes after sleeping and follows set_threads.
// ctest runs it with OMP_WAIT_POLICY=passive (workers sleep after every loop); run by hand, the
// workers spin between loops first.
#include <sphmix/parallel/for_each.hpp>

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <stdexcept>
#include <thread>
#include <vector>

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

TEST_CASE("parallel_for visits every index once, in static contiguous chunks", "[parallel]") {
  for (const int threads : {1, 2, 3}) {
    set_threads(threads);
    const int used = max_threads();  // 1 without OpenMP
    for (const index_t n : {index_t(0), index_t(1), kParallelMin - 1, kParallelMin, index_t(1000), index_t(100003)}) {
      CAPTURE(threads, n);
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
        // The split is n t / T: the caller's chunk has floor(n / T) indices.
        index_t first = 0;
        while (first < n && v.by[first] == order.front()) ++first;
        CHECK(first == n / static_cast<index_t>(used));
      }
    }
  }
  set_threads(2);
}

TEST_CASE("An exception in a loop body reaches the caller, and the team still works", "[parallel]") {
  set_threads(2);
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
  set_threads(2);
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
  set_threads(2);
  (void)visit(10000);
  // Long enough for the workers to stop spinning and sleep.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const Visits v = visit(10000);
  for (const int c : v.count) REQUIRE(c == 1);
  CHECK(runs(v).size() == static_cast<std::size_t>(max_threads()));
  set_threads(3);
  CHECK(runs(visit(10000)).size() == static_cast<std::size_t>(max_threads()));
  set_threads(1);
  CHECK(runs(visit(10000)).size() == 1);
  set_threads(2);
  CHECK(runs(visit(10000)).size() == static_cast<std::size_t>(max_threads()));
}
