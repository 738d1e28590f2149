// The tensile instability of the skeleton and its remedy, terms::SoilArtificialStress.
//  - A dry soil block in a periodic box under a uniform tensile effective stress, its lattice
//    perturbed by a small random displacement: without the artificial stress the perturbation
//    grows and the particles pair up (the smallest neighbour distance falls well below Δd);
//    with it the lattice holds. The first run is the control that makes the second able to fail.
//  - On an undisturbed lattice the lattice-free form exerts no force, also at a free
//    surface, where the paper's form pulls the outer rows outwards (Mandel's drained side).
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/setup/lattice.hpp>
#include <sphmix/step/assemblies.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>

using namespace sphmix;

namespace {

constexpr double kSoilLambda = 5583e3, kSoilShear = 8375e3, kSoilDensity = 2000, kSoilPorosity = 0.33;

StandardMixture<2> make_dry_block(double dd, const Vec<2, double>& hi) {
  MixtureParameters<2> p;
  p.spacing = dd;
  p.soil_grain_density = kSoilDensity;
  StandardMixture<2> m(WendlandC2<2>(1.2 * dd), LinearElastic<>::from_lame(kSoilLambda, kSoilShear),
                       TaitWater<>(1000, 97.5), p);
  SaturatedBox<2> b;
  b.hi = hi;
  b.spacing = dd;
  b.porosity = kSoilPorosity;
  b.grain_density = kSoilDensity;
  b.water = false;
  global_id_t id = 0;
  fill_saturated_box(b, m.soil, m.water, id);
  return m;
}

// Smallest distance between two soil particles, periodic (minimum image) over the box.
double min_distance(const StandardMixture<2>& m, const Vec<2, double>& hi) {
  const auto& x = m.soil.get<field::Position>();
  double best = std::numeric_limits<double>::infinity();
  for (index_t i = 0; i < m.soil.owned_size(); ++i)
    for (index_t j = i + 1; j < m.soil.owned_size(); ++j) {
      Vec<2, double> d = x[i] - x[j];
      for (int k = 0; k < 2; ++k) d[k] -= hi[k] * std::round(d[k] / hi[k]);
      best = std::min(best, d.norm());
    }
  return best;
}

struct TensileRun {
  double min_start;     // smallest neighbour distance / Δd after the perturbation
  double min_over_run;  // smallest over the run / Δd
  double max_speed;     // largest particle speed at the end [m/s]
};

// The block, Δd = 0.1 m, 1.2 m × 1.2 m periodic, at the uniform tensile effective stress
// σ′ = sigma I, its positions moved by up to ±jitter Δd, run for `duration` with the skeleton's
// terms of the paper, with the artificial stress `art...` or without it.
template <class... Extra>
TensileRun run_tensile(double sigma, double jitter, double duration, Extra... art) {
  const double dd = 0.1;
  const Vec<2, double> hi(1.2, 1.2);
  auto m = make_dry_block(dd, hi);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-jitter * dd, jitter * dd);
  for (auto& x : m.soil.get<field::Position>()) x += Vec<2, double>(u(rng), u(rng));
  for (auto& s : m.soil.get<field::EffectiveStress>()) s = sigma * Mat3<double>::Identity();
  using Step = SteppingPolicy<Boundaries<PeriodicBox<2>>, terms::MassAndPorosity, terms::EffectiveStressRate,
                              terms::EffectiveStressDivergence, terms::SoilArtificialViscosity, Extra...>;
  Step step(Boundaries<PeriodicBox<2>>(PeriodicBox<2>(Vec<2, double>::Zero(), hi, {true, true})),
            terms::MassAndPorosity{}, terms::EffectiveStressRate{}, terms::EffectiveStressDivergence{},
            terms::SoilArtificialViscosity{}, art...);
  TensileRun r{};
  r.min_start = min_distance(m, hi) / dd;
  r.min_over_run = r.min_start;
  const double dt = step.time_step(m).dt;
  int k = 0;
  while (m.time < duration) {
    step.step(m, dt);
    if (++k % 20 == 0) r.min_over_run = std::min(r.min_over_run, min_distance(m, hi) / dd);
  }
  r.min_over_run = std::min(r.min_over_run, min_distance(m, hi) / dd);
  for (const auto& v : m.soil.get<field::Velocity>()) r.max_speed = std::max(r.max_speed, v.norm());
  return r;
}

// Accelerations from SoilArtificialStress `art` alone on a free (no boundary) 1.2 m × 1.2 m block
// at Δd = 0.1 m, its lattice stretched by (1 + ex, 1 + ey), at the uniform stress σ′ = diag(sx, sy,
// 0). Returns the largest |a| and the net force on the column of particles at the right edge
// (x component, per unit depth) [m/s², N/m].
std::pair<double, double> free_block_force(const terms::SoilArtificialStress& art, double ex, double ey, double sx,
                                           double sy) {
  const double dd = 0.1;
  auto m = make_dry_block(dd, Vec<2, double>(1.2, 1.2));
  for (auto& x : m.soil.get<field::Position>()) x = Vec<2, double>((1 + ex) * x[0], (1 + ey) * x[1]);
  for (auto& s : m.soil.get<field::EffectiveStress>()) {
    s.setZero();
    s(0, 0) = sx;
    s(1, 1) = sy;
  }
  SteppingPolicy<Boundaries<>, terms::SoilArtificialStress> step(Boundaries<>{}, art);
  step.evaluate(m);
  double worst = 0, edge = 0;
  const double xmax = (1 + ex) * 1.15;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    worst = std::max(worst, m.soil_acc[i].norm());
    if (m.soil.get<field::Position>(i)[0] > xmax - 0.01 * dd) edge += m.soil.get<field::Mass>(i) * m.soil_acc[i][0];
  }
  return {worst, edge};
}

}  // namespace

TEST_CASE("tensile instability: a stretched lattice pairs up without the artificial stress, not with it",
          "[physics][tensile]") {
  set_threads(1);
  // σ = 200 kPa (0.9 % of M): the pairing grows from 10⁻³ Δd to ≈ 0.2 Δd within 0.1 s.
  const double sigma = 2e5, jitter = 1e-3, duration = 0.3;
  const TensileRun off = run_tensile(sigma, jitter, duration);
  const TensileRun on = run_tensile(sigma, jitter, duration, terms::SoilArtificialStress::lattice_free());
  const TensileRun paper = run_tensile(sigma, jitter, duration, terms::SoilArtificialStress::paper());
  std::printf("[tensile] smallest distance / dd: start %.4f; without %.3f (vmax %.2g m/s); lattice-free form %.4f (vmax "
              "%.2g m/s); paper's form, eps 0.2, %.3f (vmax %.2g m/s)\n",
              off.min_start, off.min_over_run, off.max_speed, on.min_over_run, on.max_speed, paper.min_over_run,
              paper.max_speed);
  CHECK(off.min_start > 0.995);
  // The control: the particles pair up.
  CHECK(off.min_over_run < 0.85);
  // The remedy: the lattice holds, and quietly.
  CHECK(on.min_over_run > 0.98);
  CHECK(on.max_speed < 0.01);
  // The paper's form at its ε = 0.2 (the library's default) resists the pairing, but does not
  // hold this lattice as the lattice-free form does (soil.hpp: it needs ε ≈ 0.3–0.4 here).
  CHECK(paper.min_over_run > off.min_over_run);
  CHECK(paper.min_over_run < on.min_over_run);
}

TEST_CASE("artificial stress: no force on an undisturbed lattice, also at a free surface", "[physics][tensile]") {
  set_threads(1);
  const double sigma = 5e3;  // Mandel's σ′_xx ≈ p₀ in magnitude
  const double rho = (1 - kSoilPorosity) * kSoilDensity, dd = 0.1;
  // Scale: the paper's pair force of one particle, ε σ/ρ² m |∇W(Δd)| ≈ ε σ/(ρ Δd) [m/s²].
  const double scale = 0.2 * sigma / (rho * dd);
  SECTION("paper's form: the truncated sum pulls the free surface outwards (the control)") {
    const auto [worst, edge] = free_block_force(terms::SoilArtificialStress::paper(), 0, 0, sigma, sigma);
    INFO("largest |a| " << worst << " m/s2, net force on the right column " << edge << " N/m");
    CHECK(worst > 0.1 * scale);
    CHECK(edge > 0);  // outwards
  }
  SECTION("lattice-free form, isotropic tension on the initial lattice") {
    const auto [worst, edge] = free_block_force(terms::SoilArtificialStress::lattice_free(), 0, 0, sigma, sigma);
    INFO("largest |a| " << worst << " m/s2 against " << scale);
    CHECK(worst <= 1e-12 * scale);
  }
  SECTION("lattice-free form, lattice stretched along x and compressed along y (Mandel's state)") {
    const auto [worst, edge] = free_block_force(terms::SoilArtificialStress::lattice_free(), 1e-3, -1e-3, sigma, -3 * sigma);
    INFO("largest |a| " << worst << " m/s2 against " << scale);
    CHECK(worst <= 1e-12 * scale);
  }
}
