// Prandtl's bearing capacity: a rigid, smooth strip footing of width B pushed at a constant
// speed into weightless soil of cohesion c and no friction (Drucker–Prager matched to
// Mohr–Coulomb in plane strain, so Tresca's k = c) carries at most q_u = (2 + π) c. Half the
// problem is modelled (a free-slip wall on the footing's axis is its symmetry plane): a 3B × 2B
// block between free-slip walls on its far side and base, free surface on top, the footing's
// half B/2 the top row's particles beside the axis (boundary/footing.hpp). The pressure is read
// as its mean over the footing's settlement from 0.03 B to 0.06 B, past the elastic rise.
#include <sphmix/boundary/footing.hpp>
#include <sphmix/physics/drucker_prager.hpp>
#include <sphmix/setup/box_faces.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/run.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <tuple>

using namespace sphmix;

namespace {

// The mean bearing pressure over the plateau, as a multiple of c.
double prandtl_plateau(double dd) {
  using V = Vec<2, double>;
  const double c = 20e3, b = 1.0, depth = 2 * b, wide = 3 * b, speed = 0.025;
  const SoilMaterial soil;
  const DruckerPrager<> law(LinearElastic<>::from_lame(soil.lambda, soil.shear_modulus),
                            MohrCoulombStrength<>::from_degrees(c, 0, 0));
  const BoxLattice<2> box{V::Zero(), V(wide, depth), dd};
  auto m = make_dry_box<2>(soil, law, box);
  BoxFaces<2> faces;  // free-slip walls (the left one the symmetry plane) ...
  faces.upper(1) = face::free_surface();  // ... and the free top
  RigidFooting<2>::Options fo;
  fo.lo = V(0, depth - dd);
  fo.hi = V(0.5 * b, depth);
  fo.speed = speed;
  fo.area = 0.5 * b;
  using B = Boundaries<PhaseGhostBox<2>, RigidFooting<2>>;
  DrySoilStep<B> step(B(make_box_boundaries<2>(faces, box, soil), RigidFooting<2>(m, fo)));
  const auto& footing = std::get<1>(step.boundaries().handlers);
  RunOptions<2> checks;
  checks.lo = V(-b, -b);
  checks.hi = V(wide + b, depth + b);
  checks.margin = b;
  double sum = 0;
  long n = 0;
  (void)run(
      step, m, 0.06 * b / speed,
      [&](const auto&, long) {
        if (footing.displacement() >= 0.03 * b) sum += footing.pressure(), ++n;
      },
      checks);
  const double q = sum / double(n) / c;
  std::printf("[footing] dd = B/%.0f: mean bearing pressure %.4f c, (2 + pi) c = %.4f c: %+.2f %%\n", b / dd, q,
              2 + std::numbers::pi, 100 * (q / (2 + std::numbers::pi) - 1));
  return q;
}

}  // namespace

// The force a footing reads: one over the whole top of an elastic column between free-slip
// walls, pushed slowly (V = 2 mm/s, the wave's stress ρ_s c_p V under 1 % of the final), needs
// the oedometric stress rate dq/dt = M V/L, L the column's length below the footing's row: H
// up to the truncated support at the footing's row, which leaves L uncertain by a fraction of
// Δd, so the error is first order in Δd. Returns dq/dt / (M V/H).
double footing_stiffness(double dd) {
  using V = Vec<2, double>;
  const SoilMaterial soil;
  const double h = 1.0, speed = 2e-3, end = 1.0;
  const BoxLattice<2> box{V::Zero(), V(1, h), dd};
  auto m = make_dry_box<2>(soil, box);
  BoxFaces<2> faces;
  faces.upper(1) = face::free_surface();
  RigidFooting<2>::Options fo;
  fo.lo = V(0, h - dd);
  fo.hi = V(1, h);
  fo.speed = speed;
  fo.area = 1.0;
  using B = Boundaries<PhaseGhostBox<2>, RigidFooting<2>>;
  DrySoilStep<B> step(B(make_box_boundaries<2>(faces, box, soil), RigidFooting<2>(m, fo)));
  const auto& footing = std::get<1>(step.boundaries().handlers);
  REQUIRE(footing.particles().size() == std::size_t(std::lround(1 / dd)));
  double sum = 0;
  long n = 0;
  (void)run(step, m, end, [&](const auto&, long) {
    if (m.time >= 0.5 * end) sum += footing.pressure() / m.time, ++n;  // q/t, the stress rate
  });
  CHECK(footing.displacement() == Approx(speed * end).epsilon(1e-9));
  const double ratio = sum / double(n) / (soil.constrained_modulus() * speed / h);
  std::printf("[footing] elastic column, dd = H/%.0f: dq/dt = %.4f M V/H\n", h / dd, ratio);
  return ratio;
}

TEST_CASE("rigid footing: pushed into an elastic column, it reads the oedometric stress, converging with dd",
          "[boundary][footing]") {
  const double coarse = footing_stiffness(0.1), fine = footing_stiffness(0.05);
  CHECK(std::abs(fine - 1) <= 0.6 * std::abs(coarse - 1));
  CHECK(fine == Approx(1).epsilon(0.05));
}

// [long]: about half a minute in release.
TEST_CASE("rigid footing: a smooth strip footing on cohesive soil reaches Prandtl's (2 + pi) c, within 5 % at B/20",
          "[boundary][footing][plasticity][long]") {
  const double exact = 2 + std::numbers::pi;
  const double coarse = prandtl_plateau(0.1);
  const double fine = prandtl_plateau(0.05);
  CHECK(coarse == Approx(exact).epsilon(0.10));
  CHECK(fine == Approx(exact).epsilon(0.05));
  CHECK(std::abs(fine - exact) < std::abs(coarse - exact));
}
