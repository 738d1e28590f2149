// Free surfaces that hold: a dry elastic block on a frictionless floor, its other faces free,
// settled under gravity by dynamic relaxation (terms::Damping) and then stepped on undamped.
// The static solution on a frictionless floor is exact: σ_zz = −ρ g (H − z), every other
// component 0, so the base row carries ρ g (H − Δd/2) and the free sides no traction.
#include "common.hpp"

#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/run.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

using namespace sphmix;

namespace {

struct SettledBlock {
  double base_error = 0;    // |mean base-row σ_zz − (−ρ g (H − Δd/2))| / ρ g (H − Δd/2)
  double side_traction = 0;  // largest |σ·n| over the side faces' particles, / ρ g H
};

template <int Dim>
SettledBlock settle_block(IntegratorKind kind, double width, double height, double spacing) {
  using V = Vec<Dim, double>;
  const double g = 9.81;
  const SoilMaterial soil;
  const double rho = soil.partial_density(), c_p = std::sqrt(soil.constrained_modulus() / rho);
  V hi = V::Constant(width);
  hi[Dim - 1] = height;
  auto m = make_dry_box<Dim>(soil, {V::Zero(), hi, spacing}, g);
  V up = V::Zero();
  up[Dim - 1] = 1;
  using Floor = Boundaries<MirrorWalls<Dim>>;
  const std::vector<WallPlane<Dim>> floor{WallPlane<Dim>{V::Zero(), up}};
  DrySoilStep<Floor, ChosenIntegrator> step(Floor(MirrorWalls<Dim>(floor, Slip::free)));
  step.integrator = kind;
  // Critical damping of the fundamental mode ω = (π/2) c_p/H for 60 e-folding times, then a
  // tenth of a second with none.
  const double omega = 0.5 * std::numbers::pi * c_p / height;
  step.template term<terms::Damping>().soil = 2 * omega;
  RunOptions<Dim> checks;
  checks.hi = hi;
  checks.lo = V::Zero();
  checks.margin = width;
  (void)run(step, m, 60 / omega, NoObserver{}, checks);
  step.template term<terms::Damping>().soil = 0;
  (void)run(step, m, m.time + 0.1, NoObserver{}, checks);

  double base = 0, side = 0;
  long n_base = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const V x = m.soil.template get<field::Position>(i);
    const Mat3<double>& s = m.soil.template get<field::EffectiveStress>(i);
    if (x[Dim - 1] < 0.8 * spacing) base += s(Dim - 1, Dim - 1), ++n_base;
    for (int d = 0; d + 1 < Dim; ++d)
      if (x[d] < 0.8 * spacing || x[d] > width - 0.8 * spacing) side = std::max(side, s.row(d).norm());
  }
  const double expected = rho * g * (height - 0.5 * spacing);
  SettledBlock out;
  out.base_error = std::abs(-base / double(n_base) - expected) / expected;
  out.side_traction = side / (rho * g * height);
  std::printf("[free surface] %d-D block %.2g m wide, %.2g m high, dd = %.3g m, %s: base sigma_zz %.3f %% off "
              "rho g (H - dd/2), largest side traction %.3f %% of rho g H\n",
              Dim, width, height, spacing, kind == IntegratorKind::midpoint ? "midpoint" : "velocity Verlet",
              100 * out.base_error, 100 * out.side_traction);
  return out;
}

}  // namespace

// With no water the stable step is the skeleton's own P wave's, c_p = √(M/ρ_s) with ρ_s the
// dry density (1 − n) ρ̃_s, not the coupled wave of a water that is not there.
TEST_CASE("a dry block's stable step is set by its skeleton's P wave", "[boundary][free-surface]") {
  const SoilMaterial soil;
  const double dd = 0.25;
  auto m = make_dry_box<2>(soil, {Vec<2, double>::Zero(), Vec<2, double>(2, 1), dd}, 9.81);
  REQUIRE(m.water.owned_size() == 0);
  using Floor = Boundaries<MirrorWalls<2>>;
  const std::vector<WallPlane<2>> floor{WallPlane<2>{Vec<2, double>::Zero(), Vec<2, double>(0, 1)}};
  const DrySoilStep<Floor> step(Floor(MirrorWalls<2>(floor, Slip::free)));
  // By hand: ρ_s = 0.67 · 2000 = 1340 kg/m³, M = 22.333 MPa, c_p = √(M/ρ_s) = 129.10 m/s;
  // at rest Δt = CFL · h/c_p = 0.2 · 1.2 · 0.25/129.10 = 4.648e-4 s (the policy's CFL 0.2).
  const TimeStepChoice c = step.time_step(m);
  REQUIRE(step.cfl == 0.2);
  CHECK(c.binding == "skeleton wave (CFL)");
  CHECK(c.dt == Approx(step.cfl * 1.2 * dd / std::sqrt(soil.constrained_modulus() / soil.partial_density()))
                    .epsilon(1e-12));
  CHECK(c.dt == Approx(4.648e-4).epsilon(2e-4));
}

// [long]: some 20 s each in release; examples/dry_block (ctest example_dry_block) runs the
// 2-D block at Δd = 0.2 m under both integrators in every configuration, the sanitizers'
// included.
TEST_CASE("a dry block on a frictionless floor settles to the exact static stress; its free sides stay free",
          "[boundary][free-surface][long]") {
  for (const IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::midpoint}) {
    const SettledBlock coarse = settle_block<2>(kind, 4.0, 2.0, 0.2);
    const SettledBlock fine = settle_block<2>(kind, 4.0, 2.0, 0.1);
    CHECK(fine.base_error <= 0.01);
    CHECK(fine.side_traction <= 0.02);
    // The free faces' error comes from the kernel's truncated support there: it falls with Δd.
    CHECK(fine.side_traction <= coarse.side_traction / 1.5);
  }
}

TEST_CASE("3-D: a dry block on a frictionless floor settles to the exact static stress; its free sides stay free",
          "[boundary][free-surface][3d][long]") {
  for (const IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::midpoint}) {
    const SettledBlock b = settle_block<3>(kind, 1.0, 1.0, 0.1);
    CHECK(b.base_error <= 0.01);
    CHECK(b.side_traction <= 0.02);
  }
}
