// Blow-up detection: the check names the phase, particle (index and global id), field, time and
// step of the first problem, and finds nothing in a healthy run.
#include "common.hpp"

#include <sphmix/step/health.hpp>

#include <catch2/catch.hpp>

#include <limits>

using namespace sphmix;
using Catch::Matchers::Contains;
using sphmix_test::Run;

namespace {

HealthCriteria<2> criteria(const Run& r) {
  HealthCriteria<2> c;
  c.lo = Vec<2, double>(0, 0);
  c.hi = Vec<2, double>(r.s.geometry.width, r.s.geometry.height);
  c.margin = r.m.kernel.support_radius();
  c.initial_dt = r.dt;
  c.min_dt_fraction = 0.5;
  return c;
}

}  // namespace

TEST_CASE("health: a healthy run has no problem", "[health]") {
  Run r(sphmix_test::coarse_scenario());
  const auto c = criteria(r);
  for (int k = 0; k < 30; ++k) {
    r.advance(1);
    const auto p = check_health(r.m, c, r.steps, r.step.time_step(r.m).dt);
    REQUIRE_FALSE(p.has_value());
  }
}

TEST_CASE("health: non-finite values are named by phase, particle, field, time and step", "[health]") {
  Run r(sphmix_test::coarse_scenario());
  r.advance(3);
  const auto c = criteria(r);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto id_w = r.m.water.get<field::GlobalId>(5);
  const auto id_s = r.m.soil.get<field::GlobalId>(11);

  SECTION("water pressure") {
    r.m.water.get<field::Pressure>(5) = nan;
    const auto p = check_health(r.m, c, r.steps);
    REQUIRE(p.has_value());
    CHECK(p->kind == HealthProblem::Kind::not_finite);
    CHECK(p->phase == "water");
    CHECK(p->index == 5);
    CHECK(p->global_id == id_w);
    CHECK(p->field == "pressure");
    CHECK(p->time == r.m.time);
    CHECK(p->step == 3);
    CHECK_THAT(p->message(), Contains("(step 3): water particle 5 (global id " + std::to_string(id_w) +
                                      "): pressure = nan is not finite"));
  }
  SECTION("one component of the soil's effective stress") {
    r.m.soil.get<field::EffectiveStress>(11)(2, 2) = std::numeric_limits<double>::infinity();
    const auto p = check_health(r.m, c, r.steps);
    REQUIRE(p.has_value());
    CHECK(p->phase == "soil");
    CHECK(p->index == 11);
    CHECK(p->global_id == id_s);
    CHECK(p->field == "effective_stress");
    CHECK_THAT(p->value, Contains("inf"));
  }
  SECTION("a position is reported as such") {
    r.m.water.get<field::Position>(5)[1] = nan;
    const auto p = check_health(r.m, c, r.steps);
    REQUIRE(p.has_value());
    CHECK(p->field == "position");
    CHECK(p->index == 5);
  }
  SECTION("require_healthy throws BlowUpError with the same message") {
    r.m.water.get<field::Density>(5) = nan;
    CHECK_THROWS_AS(require_healthy(r.m, c, r.steps), BlowUpError);
    CHECK_THROWS_WITH(require_healthy(r.m, c, r.steps), Contains("blow-up at t = ") && Contains("density = nan"));
  }
}

TEST_CASE("health: a particle that leaves the domain", "[health]") {
  Run r(sphmix_test::coarse_scenario());
  const auto c = criteria(r);
  // Within the margin (the kernel support) beyond a wall is still inside.
  r.m.soil.get<field::Position>(3) = Vec<2, double>(-0.9 * c.margin, 5.0);
  {
    const auto inside = check_health(r.m, c, 0);
    CHECK_FALSE(inside.has_value());
    if (inside) WARN(inside->message());
  }
  r.m.soil.get<field::Position>(3) = Vec<2, double>(-1.1 * c.margin, 5.0);
  const auto p = check_health(r.m, c, 0);
  REQUIRE(p.has_value());
  CHECK(p->kind == HealthProblem::Kind::outside_domain);
  CHECK(p->phase == "soil");
  CHECK(p->index == 3);
  CHECK(p->field == "position");
  CHECK_THAT(p->detail, Contains("outside the domain"));
}

TEST_CASE("health: a collapsing stable time step names the fastest particle", "[health]") {
  Run r(sphmix_test::coarse_scenario());
  const auto c = criteria(r);
  CHECK_FALSE(check_health(r.m, c, 0, r.step.time_step(r.m).dt).has_value());
  // Δt = C h/(c_u + |v|max): |v| = 2 c_u brings the limit to a third of its initial value.
  const double cu = undrained_wave_speed(r.s);
  r.m.water.get<field::Velocity>(8) = Vec<2, double>(0.0, -2.0 * cu);
  const double limit = r.step.time_step(r.m).dt;
  CHECK(limit == Approx(r.dt / 3).epsilon(1e-6));
  const auto p = check_health(r.m, c, 0, limit);
  REQUIRE(p.has_value());
  CHECK(p->kind == HealthProblem::Kind::dt_collapse);
  CHECK_THAT(p->detail, Contains("fastest: water particle 8"));
}

TEST_CASE("a requested time step beyond the stability limit names the key, the value and the limit",
          "[health][scenario]") {
  ConsolidationScenario s = sphmix_test::coarse_scenario();
  const ConsolidationMixture m = make_consolidation_mixture(s);
  // The limit is the coupled-wave CFL limit C h/c_u of the initial state (physics.md).
  const double limit = s.numerics.cfl * s.smoothing_length() / undrained_wave_speed(s);
  const TimeStepChoice automatic = consolidation_time_step(s, m);
  CHECK(automatic.dt == Approx(limit).epsilon(1e-12));
  CHECK(automatic.binding == "coupled wave (CFL)");
  s.numerics.time_step = 0.5 * limit;
  CHECK(consolidation_time_step(s, m).dt == 0.5 * limit);
  s.numerics.time_step = 1.01 * automatic.dt;
  try {
    (void)consolidation_time_step(s, m);
    FAIL("no ScenarioError");
  } catch (const ScenarioError& e) {
    CHECK(e.key() == "numerics.time_step");
    CHECK_THAT(e.what(),
               Contains("numerics.time_step = " + detail::scenario::format_number(1.01 * automatic.dt) +
                        " is outside the allowed range [0, " + detail::scenario::format_number(automatic.dt) + "]") &&
                   Contains("coupled wave (CFL) with numerics.cfl = 0.25"));
  }
}
