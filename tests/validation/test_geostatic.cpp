// Geostatic stage and two-stage consolidation, short version (physics.md §4): the paper's layer
// (2 m wide strip, Δd = 0.5 m) with gravity stays at hydrostatic/geostatic rest under its servo
// plate for 0.5 s; the 15 kPa load is then applied on that state in memory and the excess pore
// pressure over the stage-1 state follows 1-D Biot (Duhamel over the measured plate stress)
// within the paper case's bound, 5 % of the load for t >= 0.5 s, up to 5 s after loading (with
// the difference-form water pressure gradient; see GeostaticCase::pressure_form). Full run at
// Δd = 0.25 m: `verification geostatic --spacing 0.25`.
#include <sphmix/scenario/geostatic.hpp>

#include <catch2/catch.hpp>

#include <cstdio>

using namespace sphmix;

TEST_CASE("geostatic rest under gravity, then consolidation on the equilibrated state follows Biot",
          "[validation][geostatic]") {
  set_threads(1);  // a few hundred particles: threads would only contend on the shared machine
  GeostaticCase c;
  c.consolidation_time = 5.0;
  c.profile_times = {0.5, 1.0, 2.0, 5.0};
  const GeostaticResult r = run_geostatic(c);
  std::printf(
      "[geostatic] stage 1 (%.2f s): p vs hydrostatic %.3f %%, sigma'_v vs geostatic %.3f %%, K0 %.3f %%, "
      "p drift %.3f %% of max p, max displacement %.3e m = %.4f x gamma' H^2/(2M); stage 2: worst |p - p_Biot| "
      "for t >= 0.5 s %.2f %% of the load; %ld steps, %.2f s\n",
      c.geostatic_time, 100 * r.p_error, 100 * r.sv_error, 100 * r.k0_error, 100 * r.p_drift, r.displacement,
      r.displacement / r.settle_scale, 100 * r.worst_late, r.steps, r.wall_seconds);
  CHECK(r.p_error <= 0.01);
  CHECK(r.sv_error <= 0.01);
  CHECK(r.k0_error <= 0.05);
  CHECK(r.p_drift <= 0.01);
  CHECK(r.displacement <= 0.05 * r.settle_scale);
  REQUIRE(r.profiles.size() == 4);
  CHECK(r.worst_late <= 0.05);
}
