// LoadHistory (verification/load_history.hpp): the interpretation of the samples (zero before
// the first, linear between, constant after, right-continuous jumps), the checks on add, and
// compression within its tolerance. Every expected value is the interpolation worked by hand.
#include <sphmix/verification/load_history.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using sphmix::verification::LoadHistory;

TEST_CASE("LoadHistory: zero before, linear between, constant after, jumps right-continuous",
          "[verification][load_history]") {
  LoadHistory h;
  CHECK(h.empty());
  CHECK(h.stress(1.0) == 0.0);
  h.add(1.0, 100.0);  // a step to 100 Pa at 1 s
  h.add(3.0, 300.0);  // then linear to 300 Pa at 3 s
  h.add(3.0, -50.0);  // a jump down at 3 s
  h.add(5.0, -50.0);  // constant
  CHECK(h.size() == 4);
  CHECK(h.stress(0.999) == 0.0);
  CHECK(h.stress(1.0) == 100.0);
  CHECK(h.stress(2.0) == Approx(200.0).epsilon(1e-15));  // halfway along 100 → 300
  CHECK(h.stress(2.5) == Approx(250.0).epsilon(1e-15));
  CHECK(h.stress(3.0) == -50.0);  // the later sample at a jump
  CHECK(h.stress(4.0) == -50.0);
  CHECK(h.stress(1e9) == -50.0);  // the last value ever after
  CHECK(LoadHistory::step(7.0, 2.0).stress(1.9) == 0.0);
  CHECK(LoadHistory::step(7.0, 2.0).stress(2.0) == 7.0);
  const LoadHistory ramp = LoadHistory::ramp(10.0, 4.0, 1.0);
  CHECK(ramp.stress(1.0) == 0.0);
  CHECK(ramp.stress(2.0) == Approx(2.5).epsilon(1e-15));
  CHECK(ramp.stress(9.0) == 10.0);
}

TEST_CASE("LoadHistory::add refuses non-finite values and going back in time, naming them",
          "[verification][load_history]") {
  LoadHistory h;
  h.add(1.0, 5.0);
  CHECK_THROWS_WITH(h.add(0.5, 5.0), Catch::Contains("time 0.5 is earlier than the last sample's 1"));
  CHECK_THROWS_WITH(h.add(2.0, std::numeric_limits<double>::infinity()), Catch::Contains("must be finite"));
  CHECK_THROWS_WITH(h.add(std::nan(""), 1.0), Catch::Contains("must be finite"));
  CHECK(h.size() == 1);  // nothing half-added
  h.add(1.0, 6.0);       // an equal time is a jump, allowed
  CHECK(h.size() == 2);
}

TEST_CASE("LoadHistory::compressed stays within its tolerance between and at the samples",
          "[verification][load_history]") {
  // A zigzag of ±1 Pa on a line: a tolerance of 2 Pa lets the line through, 0.5 Pa does not.
  LoadHistory h;
  for (int i = 0; i <= 200; ++i) h.add(0.01 * i, 10.0 * i + (i % 2 == 0 ? 1.0 : -1.0));
  for (const double tol : {0.5, 2.0}) {
    const LoadHistory c = h.compressed(tol);
    CAPTURE(tol, c.size());
    CHECK(c.samples().front().time == h.samples().front().time);
    CHECK(c.samples().back().time == h.samples().back().time);
    for (int i = 0; i < 400; ++i) {
      const double t = 0.005 * i;
      CHECK(std::abs(c.stress(t) - h.stress(t)) <= tol * (1.0 + 1e-12));
    }
    if (tol < 1.0) CHECK(c.size() == h.size());  // every chord misses a ±1 Pa corner
    if (tol > 1.0) CHECK(c.size() < h.size() / 10);
  }
}
