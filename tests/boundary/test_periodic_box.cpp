// Periodic images (boundary/periodic.hpp) on boxes narrower than two support radii: a uniform
// lattice, periodic along every axis, is the infinite lattice, so every particle's kernel sum
// Σ_j V_j W_ij must be the infinite lattice's, Δd^D Σ_{p ∈ Z^D} W(Δd |p|), summed here over
// the lattice offsets directly. With one image an axis a particle within reach of both faces
// of a narrow box saw only one side's images. A period below a quarter of the support radius
// is an error that names the axis.
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/assemblies.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

using namespace sphmix;

namespace {

template <int D>
double lattice_sum(const WendlandC2<D>& kernel, double dd) {
  const int r = int(std::ceil(kernel.support_radius() / dd)) + 1;
  double sum = 0;
  std::array<int, D> p{};
  p.fill(-r);
  while (true) {
    double d2 = 0;
    for (int d = 0; d < D; ++d) d2 += double(p[d] * p[d]);
    sum += std::pow(dd, D) * kernel.value(dd * std::sqrt(d2));
    int d = 0;
    for (; d < D; ++d) {
      if (++p[d] <= r) break;
      p[d] = -r;
    }
    if (d == D) break;
  }
  return sum;
}

// Largest relative departure of a particle's kernel sum from the infinite lattice's, on a
// box of `cells` spacings a side, periodic along every axis.
template <int D>
double worst_kernel_sum(int cells) {
  const double dd = 0.1;
  const SoilMaterial soil;
  const Vec<D, double> hi = Vec<D, double>::Constant(cells * dd);
  auto m = make_dry_box<D>(soil, BoxLattice<D>{Vec<D, double>::Zero(), hi, dd}, 0.0);
  std::array<bool, D> all{};
  all.fill(true);
  using B = Boundaries<PeriodicBox<D>>;
  DrySoilStep<B> step{B(PeriodicBox<D>(Vec<D, double>::Zero(), hi, all))};
  step.evaluate(m);
  const double expected = lattice_sum<D>(m.kernel, dd);
  double worst = 0;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    double s = 0;
    m.soil_soil.for_each(i, [&](const auto& pr) { s += m.soil_volume[pr.j] * pr.w; });
    worst = std::max(worst, std::abs(s - expected) / expected);
  }
  return worst;
}

}  // namespace

TEST_CASE("periodic box: narrow periods see every image", "[boundary][periodic]") {
  // h = 1.2 Δd, support radius 2.4 Δd: 6 cells are wider than two supports, 3 are narrower
  // than two and 1 narrower than one (images three periods away).
  for (const int cells : {6, 3, 2, 1}) {
    CAPTURE(cells);
    CHECK(worst_kernel_sum<2>(cells) <= 1e-13);
  }
  for (const int cells : {3, 2}) {
    CAPTURE(cells);
    CHECK(worst_kernel_sum<3>(cells) <= 1e-13);
  }
}

TEST_CASE("periodic box: a period below a quarter of the support radius is an error naming the axis",
          "[boundary][periodic]") {
  const SoilMaterial soil;
  auto m = make_dry_box<2>(soil, BoxLattice<2>{Vec<2, double>::Zero(), Vec<2, double>(0.5, 0.5), 0.5}, 0.0);
  using B = Boundaries<PeriodicBox<2>>;
  // Period 0.1 m along y against a support radius of 1.2 m.
  DrySoilStep<B> step{B(PeriodicBox<2>(Vec<2, double>::Zero(), Vec<2, double>(4.0, 0.1), {true, true}))};
  std::string what;
  try {
    step.evaluate(m);
  } catch (const std::invalid_argument& e) {
    what = e.what();
  }
  CHECK(what.find("PeriodicBox: the period along axis 1") == 0);
}
