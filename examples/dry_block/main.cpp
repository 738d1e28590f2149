// A dry elastic block on a frictionless floor, its other faces free: settled under gravity by
// dynamic relaxation, then stepped on undamped; once for each integrator. On a frictionless
// floor the static stress is exactly σ_yy = −ρ g (H − y), σ_xx = σ_xy = 0: the example checks
// the base row's σ_yy within 1 % of ρ g (H − Δd/2) and the side columns' traction (σ_xx, σ_xy)
// within 2 % of ρ g H, and exits 1 if either fails. Argument: the spacing Δd [m] (0.2).
#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/run.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

int main(int argc, char** argv) try {
  using namespace sphmix;
  using V = Vec<2, double>;
  const double width = 4.0, height = 2.0, g = 9.81;
  const double spacing = argc > 1 ? std::stod(argv[1]) : 0.2;  // Δd [m], a divisor of 2 m
  const SoilMaterial soil;  // the paper's skeleton, dry
  const double rho = soil.partial_density(), c_p = std::sqrt(soil.constrained_modulus() / rho);
  int failures = 0;
  for (const IntegratorKind kind : {IntegratorKind::velocity_verlet, IntegratorKind::midpoint}) {
    auto m = make_dry_box<2>(soil, {V(0, 0), V(width, height), spacing}, g);
    using Floor = Boundaries<MirrorWalls<2>>;  // one free-slip ghost wall: the floor
    const std::vector<WallPlane<2>> floor{WallPlane<2>{V(0, 0), V(0, 1)}};
    DrySoilStep<Floor, ChosenIntegrator> step(Floor(MirrorWalls<2>(floor, Slip::free)));
    step.integrator = kind;
    // Dynamic relaxation: critical damping of the block's fundamental mode, ω = (π/2) c_p/H,
    // for 60 of its periods' e-folding times; then 0.2 s with no damping at all.
    const double omega = 0.5 * std::numbers::pi * c_p / height;
    step.term<terms::Damping>().soil = 2 * omega;
    RunOptions<2> checks;
    checks.lo = V(0, 0);
    checks.hi = V(width, height);
    checks.margin = 0.5 * width;  // a free face may bulge; a particle far beyond it has blown up
    run(step, m, 60 / omega, NoObserver{}, checks);
    step.term<terms::Damping>().soil = 0;
    const RunSummary r = run(step, m, m.time + 0.2, NoObserver{}, checks);

    double base = 0, side = 0;
    long n_base = 0;
    for (index_t i = 0; i < m.soil.owned_size(); ++i) {
      const V x0 = m.soil.get<field::Position>(i);
      const auto& s = m.soil.get<field::EffectiveStress>(i);
      if (x0[1] < 0.8 * spacing) base += s(1, 1), ++n_base;  // the base row (it has settled < Δd/5)
      if (x0[0] < 0.8 * spacing || x0[0] > width - 0.8 * spacing)
        side = std::max(side, std::hypot(s(0, 0), s(0, 1)));
    }
    const double expected = -rho * g * (height - 0.5 * spacing), scale = rho * g * height;
    const double base_error = std::abs(base / double(n_base) - expected) / std::abs(expected);
    std::printf("%s (%ld steps of %.3g s after relaxing): base sigma_yy %.0f Pa, expected %.0f Pa (%.2f %%); "
                "largest side traction %.0f Pa (%.2f %% of rho g H)\n",
                kind == IntegratorKind::midpoint ? "midpoint" : "velocity Verlet", r.steps, r.dt,
                base / double(n_base), expected, 100 * base_error, side, 100 * side / scale);
    failures += base_error > 0.01 || side > 0.02 * scale;
  }
  return failures == 0 ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "dry_block: %s\n", e.what());
  return 2;
}
