// The thread governor (parallel/governor.hpp) as a state machine over made-up loop times: it
// keeps the faster count, finds a busy machine within a couple of windows, pays little for its
// trials, and comes back when the contention ends.
#include <sphmix/parallel/governor.hpp>

#include <catch2/catch.hpp>

#include <functional>

using sphmix::detail::ThreadGovernor;

namespace {
constexpr int W = ThreadGovernor::kWindowLoops;

// Runs `loops` loops whose time on c threads is cost(c); returns the total time.
double drive(ThreadGovernor& g, int max_threads, long loops, const std::function<double(int)>& cost) {
  double total = 0;
  long out_of_range = 0;
  for (long k = 0; k < loops; ++k) {
    const int c = g.threads(max_threads);
    if (c < 1 || c > max_threads) ++out_of_range;
    const double t = cost(c);
    g.record(t);
    total += t;
  }
  CHECK(out_of_range == 0);  // every count within [1, max_threads]
  return total;
}
}  // namespace

TEST_CASE("The governor takes the full count on a quiet machine and pays little for its trials", "[parallel]") {
  ThreadGovernor g;
  // Two threads run a loop in 0.6 of one thread's time.
  auto quiet = [](int c) { return c == 2 ? 0.6 : 1.0; };
  const long loops = 400L * W;
  const double total = drive(g, 2, loops, quiet);
  CHECK(g.incumbent() == 2);
  // One window on one thread at the start; each later trial of one thread is cut short at
  // (1 + margin) of a two-thread window, and losing trials back off to one in kMaxBackoff
  // windows: the whole run within 2 % of always-two.
  const double best = 0.6 * double(loops);
  CHECK(total <= 1.02 * best);
  CHECK(g.backoff() == ThreadGovernor::kMaxBackoff);
}

TEST_CASE("The governor stays on one thread when the other is contended, and its trials cost little",
          "[parallel]") {
  ThreadGovernor g;
  // A busy process holds a core: every two-thread loop waits a time slice at its join.
  auto busy = [](int c) { return c == 2 ? 30.0 : 1.0; };
  drive(g, 2, 2L * W, busy);
  CHECK(g.incumbent() == 1);
  // Over a run, the trials of two threads (each cut short after 1 + margin of a one-thread
  // window, i.e. after a few 30-unit loops) cost under 3 % against always-one.
  const long loops = 2000L * W;
  ThreadGovernor h;
  const double total = drive(h, 2, loops, busy);
  const double best = 1.0 * double(loops);
  CHECK(total <= 1.03 * best);
  // Also when the machine gets busy after the governor has taken two threads: found within
  // one window and a few loops.
  ThreadGovernor late;
  drive(late, 2, 10L * W, [](int c) { return c == 2 ? 0.6 : 1.0; });
  REQUIRE(late.incumbent() == 2);
  drive(late, 2, long(ThreadGovernor::kMaxBackoff + 2) * W, busy);
  CHECK(late.incumbent() == 1);
}

TEST_CASE("The governor takes the threads back when the contention ends, and restarts on a new maximum",
          "[parallel]") {
  ThreadGovernor g;
  drive(g, 2, 20L * W, [](int c) { return c == 2 ? 30.0 : 1.0; });
  REQUIRE(g.incumbent() == 1);
  // The busy process ends: two threads are faster again, found within kMaxBackoff + 2 windows.
  drive(g, 2, long(ThreadGovernor::kMaxBackoff + 2) * W, [](int c) { return c == 2 ? 0.6 : 1.0; });
  CHECK(g.incumbent() == 2);
  // Four threads, each halving the time, but the machine has only two free cores: four is
  // slower than two, and the governor settles on two (halving from four), then stays.
  auto four = [](int c) { return c == 1 ? 1.0 : c == 2 ? 0.55 : 0.9; };
  drive(g, 4, 50L * W, four);
  CHECK(g.incumbent() == 2);
  drive(g, 4, 200L * W, four);
  CHECK(g.incumbent() == 2);
  // Noise within the margin does not move the count: two threads taken while they were clearly
  // faster, then hardly faster, with ±2 % noise.
  ThreadGovernor n;
  drive(n, 2, 4L * W, [](int c) { return c == 2 ? 0.6 : 1.0; });
  REQUIRE(n.incumbent() == 2);
  long k = 0;
  drive(n, 2, 300L * W, [&](int c) { return (c == 2 ? 0.6 : 0.62) * (1.0 + 0.02 * double((k++ % 7) - 3) / 3.0); });
  CHECK(n.incumbent() == 2);
}
