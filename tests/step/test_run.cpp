// run(): equal whole steps that end on end_time, the observer after each, a fixed step past
// the stability limit refused, and a state gone bad stopped at the next check.
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/run.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace sphmix;

namespace {

using RunTestStep = PaperMixtureStep<WallsAndPlates<2>, VelocityVerlet>;

// A 1 m × 1 m saturated box (Δd = 0.25 m) in a closed ghost box, at rest, with gravity.
struct RunTestCase {
  StandardMixture<2> m = make_saturated_box<2>(SoilMaterial{}, WaterMaterial{},
                                               {Vec<2, double>(0, 0), Vec<2, double>(1, 1), 0.25}, 9.81);
  RunTestStep step{WallsAndPlates<2>(GhostBox<2>({{Vec<2, double>(0, 0), Vec<2, double>(1, 0)},
                                                   {Vec<2, double>(1, 0), Vec<2, double>(-1, 0)},
                                                   {Vec<2, double>(0, 0), Vec<2, double>(0, 1)},
                                                   {Vec<2, double>(0, 1), Vec<2, double>(0, -1)}},
                                                  {}, Slip::free))};
};

}  // namespace

TEST_CASE("run: equal whole steps end on end_time, the observer sees each", "[step][run]") {
  RunTestCase c;
  const double limit = c.step.time_step(c.m).dt;
  const double end_time = 7.3 * limit;  // not a whole number of limits
  long seen = 0;
  double last_time = 0;
  const RunSummary r = run(c.step, c.m, end_time, [&](const auto& m, long k) {
    ++seen;
    CHECK(k == seen);
    CHECK(m.time > last_time);
    last_time = m.time;
  });
  CHECK(r.steps == 8);  // ceil(7.3)
  CHECK(seen == 8);
  CHECK(r.dt == Approx(end_time / 8).epsilon(1e-14));
  CHECK(r.dt <= limit);
  CHECK(r.stable_dt == limit);
  CHECK(c.m.time == Approx(end_time).epsilon(1e-12));
  // Going on from where it stopped, with a fixed step: 0.5 limit over 2 limits is 4 steps.
  const RunSummary more = run(c.step, c.m, end_time + 2 * limit, NoObserver{}, RunOptions<2>{0.5 * limit});
  CHECK(more.steps == 4);
  CHECK(c.m.time == Approx(end_time + 2 * limit).epsilon(1e-12));
}

TEST_CASE("run: a fixed step past the stability limit, or an end before the start, is refused", "[step][run]") {
  RunTestCase c;
  const double limit = c.step.time_step(c.m).dt;
  std::string what;
  try {
    (void)run(c.step, c.m, 1.0, NoObserver{}, RunOptions<2>{1.5 * limit});
  } catch (const std::invalid_argument& e) {
    what = e.what();
  }
  CHECK(what.find("past the stability limit") != std::string::npos);
  CHECK(what.find("coupled wave") != std::string::npos);
  CHECK(c.m.time == 0.0);  // nothing was stepped
  CHECK_THROWS_AS(run(c.step, c.m, 0.0), std::invalid_argument);
}

TEST_CASE("run: a state gone bad stops the run at the next check, naming the particle", "[step][run]") {
  RunTestCase c;
  const double limit = c.step.time_step(c.m).dt;
  // The observer poisons one water particle's density after step 3; step 4 spreads the NaN
  // (pressure, forces) and the check after it stops the run before the observer sees it.
  long last = 0;
  bool threw = false;
  try {
    (void)run(c.step, c.m, 20 * limit, [&](auto& m, long k) {
      last = k;
      if (k == 3) m.water.template get<field::Density>(5) = std::numeric_limits<double>::quiet_NaN();
    });
  } catch (const BlowUpError& e) {
    threw = true;
    const std::string what = e.what();
    INFO(what);
    CHECK(e.problem().step == 4);
    CHECK(e.problem().kind == HealthProblem::Kind::not_finite);
    CHECK((e.problem().phase == "soil" || e.problem().phase == "water"));
    CHECK(what.find("(step 4)") != std::string::npos);
    CHECK(what.find(" particle ") != std::string::npos);
  }
  CHECK(threw);
  CHECK(last == 3);  // the observer did not see the bad state
}
