// Darcy seepage and heave, short versions (scenario/seepage.hpp, physics.md §4 "Darcy
// column"). A 1 m column at Δd = 0.05 m under gravity, fed at its base by an InflowBuffer held
// at p_b = p_hydrostatic(H) + γ_w i H and drained at the water table through a second one (p = 0).
//  - Head difference, i = 0.5: the flow is steady after ≈ 0.1 s (consolidation time 4H²/(π²c_v)
//    ≈ 0.03 s); q = n(v_f − v_s) is within 2 % of k i over 0.2–0.3 s and p is linear.
//  - The flux holds while the water moves on through the skeleton (0.8 s, offset ≈ 0.2 Δd of
//    the two lattices): the pore-pressure coupling uses cross-phase kernel corrections and a
//    first-order p̄, exact for a linear pressure at any offset (with the own-phase corrections
//    it fell to 0.82 k i; docs/validation.md).
//  - Heave: i swept from 0.95 i_c to 1.25 i_c (0.33 i_c/s); the base effective stress reaches
//    zero within 5 % of i_c = (1 − n)(ρ̃_s − ρ̃_f)/ρ̃_f, and the skeleton then lifts off.
//  - FALLBACK, a different check (not the head-difference test): a periodic box with a held
//    skeleton whose water is pushed by the body force g i; Darcy's law gives q = k i exactly.
#include <sphmix/scenario/seepage.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace sphmix;

TEST_CASE("Darcy seepage under a head difference: steady flux k i and a linear pressure profile",
          "[validation][seepage]") {
  set_threads(1);
  SeepageCase c;
  c.end_time = 0.3;
  c.average_over = 0.1;
  const SeepageResult r = run_seepage(c);
  std::printf("seepage: q/(k i) = %.4f, linearity %.2f %%, profile %.2f %%, slope %.4f, inflow %.4e, outflow %.4e\n",
              r.flux / r.flux_ref, 100 * r.linearity_error, 100 * r.profile_error, r.profile_slope, r.inflow,
              r.outflow);
  CHECK(r.flux_ref == Approx(c.base.soil.conductivity * 0.5));
  CHECK(std::abs(r.flux / r.flux_ref - 1) <= 0.02);
  // Linear profile: the rows' excess pressure off its own least-squares line by ≤ 2 % of γ_w i H,
  // and that line's slope γ_w i within 2 %.
  CHECK(r.linearity_error <= 0.02);
  CHECK(std::abs(r.profile_slope - 1) <= 0.02);
  // The reservoir supplies what the column passes: the buffer's inflow is the Darcy flux.
  CHECK(std::abs(r.inflow / r.flux_ref - 1) <= 0.02);
  // Below i_c the skeleton stays on its base.
  CHECK_FALSE(r.heaved());
}

TEST_CASE("Darcy seepage: the flux holds while the water moves through the skeleton", "[validation][seepage][long]") {
  set_threads(1);
  SeepageCase c;
  c.end_time = 0.8;
  c.average_over = 0.1;
  const SeepageResult r = run_seepage(c);
  std::printf("seepage, 0.8 s: q/(k i) = %.4f (water displaced %.2f spacings through the skeleton)\n",
              r.flux / r.flux_ref, r.flux / c.base.soil.porosity * c.end_time / c.base.geometry.spacing);
  CHECK(std::abs(r.flux / r.flux_ref - 1) <= 0.02);
}

TEST_CASE("Heave: the column lifts off its base at the critical gradient", "[validation][seepage][long]") {
  set_threads(1);
  HeaveCase c;
  // 1/3 i_c per second (close to the example's 0.3), through i_c to 1.25 i_c: with the exact
  // cross-phase coupling the freed column lifts its bottom row 0.01 Δd at ≈ 1.10–1.2 i_c.
  c.start = 0.95;
  c.stop = 1.25;
  c.sweep_time = 0.9;
  const HeaveResult r = run_heave(c);
  const double n = c.base.soil.porosity;
  const double i_c = (1 - n) * (c.base.soil.grain_density - c.base.water.density) / c.base.water.density;
  std::printf("heave: i_c = %.4f; base stress 0 at %.4f i_c, lift-off at %.4f i_c\n", i_c, r.onset_stress / i_c,
              r.onset_lift / i_c);
  CHECK(r.i_c == Approx(i_c));
  REQUIRE(std::isfinite(r.onset_stress));
  CHECK(std::abs(r.onset_stress / i_c - 1) <= 0.05);
  // Lift-off (bottom row risen by 0.01 Δd) follows, once the freed column has accelerated:
  // reported, and it must come after the base stress has gone.
  REQUIRE(std::isfinite(r.onset_lift));
  CHECK(r.onset_lift > r.onset_stress);
}

TEST_CASE("Fallback (not the head-difference test): body-force-driven Darcy flux in a periodic box",
          "[validation][seepage]") {
  set_threads(1);
  BodyForceDarcyCase c;
  const BodyForceDarcyResult r = run_body_force_darcy(c);
  std::printf("body force: q/(k i) = %.5f after %.0f drag relaxation times\n", r.flux / r.flux_ref,
              c.end_time / r.relaxation);
  CHECK(c.end_time > 20 * r.relaxation);
  CHECK(std::abs(r.flux / r.flux_ref - 1) <= 0.02);
}
