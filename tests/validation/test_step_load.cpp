// Step-load dynamics, short version: a 10 m column at Δd = 0.5 m loaded suddenly on its
// drained top rings at c_u/(4H) (physics.md §2): the frequency of the base pressure's
// excess over Biot's quasi-static solution within 5 %, for both integrators, and the decay
// reported. The full run is `verification step-load` (examples/verification).
#include <sphmix/scenario/step_load.hpp>

#include <catch2/catch.hpp>

#include <cstdio>

using namespace sphmix;

namespace {

template <class Integrator>
void check(const char* label) {
  StepLoadCase c;
  c.base.geometry.width = 1.0;
  c.periods = 3;
  set_threads(1);  // a few hundred particles: threads would only contend on the shared machine
  const StepLoadResult r = run_step_load<Integrator>(c);
  const double err_p = r.base_pressure.frequency / r.f_ref - 1;
  const double err_s = r.settlement.frequency / r.f_ref - 1;
  std::printf(
      "[step load] %s: c_u = %.2f m/s, f_ref = c_u/4H = %.4f Hz; base pressure f = %.4f Hz (%+.2f %%), "
      "log decrement %.3f; settlement f = %.4f Hz (%+.2f %%), log decrement %.3f; max base p / p0 = %.3f; "
      "%ld steps, %.2f s\n",
      label, r.c_u, r.f_ref, r.base_pressure.frequency, 100 * err_p, r.base_pressure.log_decrement,
      r.settlement.frequency, 100 * err_s, r.settlement.log_decrement, r.p_base_max / r.p0, r.steps, r.wall_seconds);
  CHECK(std::abs(err_p) <= 0.05);
  CHECK(std::abs(err_s) <= 0.05);
  // It does ring: the base pressure overshoots the undrained p0 by far (2p0 undamped).
  CHECK(r.p_base_max >= 1.5 * r.p0);
}

}  // namespace

TEST_CASE("a suddenly loaded saturated column rings at c_u/(4H) (midpoint integrator)", "[validation][step-load]") {
  check<Midpoint>("midpoint");
}

TEST_CASE("a suddenly loaded saturated column rings at c_u/(4H) (velocity Verlet)", "[validation][step-load]") {
  check<VelocityVerlet>("velocity Verlet");
}
