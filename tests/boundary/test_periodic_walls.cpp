// A periodic axis beside ghost walls (boundary/periodic.hpp listed before
// boundary/mirror_wall.hpp): the walls mirror the periodic images too, so a layer periodic
// along x (and y in 3-D) between a floor and a ceiling is the same everywhere along the
// periodic axes. The check is that symmetry: with a state that varies with depth only, every
// rate of every particle in a row (the accelerations and density, porosity and stress rates of
// both phases, from every term of the paper's assembly) equals its row's mean to round-off,
// at the seam as in the middle. Listed the other way round (walls first), the seam's corner
// images are missing, and the rows beside floor and ceiling are not uniform: the control that
// shows the check can fail.
#include <sphmix/boundary/mirror_wall.hpp>
#include <sphmix/boundary/periodic.hpp>
#include <sphmix/setup/saturated_box.hpp>
#include <sphmix/step/assemblies.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

using namespace sphmix;

namespace {

template <int D>
std::vector<WallPlane<D>> floor_and_ceiling(double top) {
  WallPlane<D> lo{Vec<D, double>::Zero(), Vec<D, double>::Unit(D - 1)};
  WallPlane<D> hi{Vec<D, double>::Unit(D - 1) * top, -Vec<D, double>::Unit(D - 1)};
  return {lo, hi};
}

// A saturated layer with a state that depends on depth alone: σ′ and p rising with depth, a
// shear flow of the skeleton along x, and vertical flows of both phases that compress some
// rows and stretch others (so that every rate is of its own size, none only round-off).
template <int D>
StandardMixture<D> layered_state(double side, double height, double dd) {
  const SoilMaterial soil;
  const WaterMaterial water;
  Vec<D, double> hi = Vec<D, double>::Constant(side);
  hi[D - 1] = height;
  auto m = make_saturated_box<D>(soil, water, BoxLattice<D>{Vec<D, double>::Zero(), hi, dd}, 0.0);
  const double pi = std::numbers::pi;
  for (index_t i = 0; i < m.soil.owned_size(); ++i) {
    const double z = m.soil.template get<field::Position>(i)[D - 1] / height;
    Mat3<double>& s = m.soil.template get<field::EffectiveStress>(i);
    s = Mat3<double>::Zero();
    s(2, 2) = s(0, 0) = -(1000 + 4000 * z * z);
    s(D - 1, D - 1) = -(2000 + 6000 * z * z);
    s(0, D - 1) = s(D - 1, 0) = 500 * std::sin(pi * z);
    m.soil.template get<field::Velocity>(i) =
        0.01 * std::sin(pi * z) * Vec<D, double>::Unit(0) + 0.003 * std::cos(pi * z) * Vec<D, double>::Unit(D - 1);
  }
  const auto& eos = m.water_eos;
  for (index_t a = 0; a < m.water.owned_size(); ++a) {
    const double z = m.water.template get<field::Position>(a)[D - 1] / height;
    const double n = m.water.template get<field::Porosity>(a);
    m.water.template get<field::Density>(a) = n * eos.density(3000 + 5000 * z * z);
    m.water.template get<field::Velocity>(a) = 0.002 * std::cos(pi * z) * Vec<D, double>::Unit(D - 1);
  }
  return m;
}

// Largest departure of a rate from its row's mean, over all rows, relative to the largest
// value of the same rate (all its components) anywhere.
template <class M>
double row_spread(const M& m, double dd) {
  constexpr int D = M::dim;
  double worst = 0;
  auto check = [&](const auto& set, auto value, int components) {
    const auto& x = set.template get<field::Position>();
    auto row = [&](index_t i) { return std::lround(x[i][D - 1] / dd * 4); };
    double scale = 0;
    for (index_t i = 0; i < set.owned_size(); ++i)
      for (int c = 0; c < components; ++c) scale = std::max(scale, std::abs(value(i, c)));
    REQUIRE(scale > 0);
    for (int c = 0; c < components; ++c) {
      std::map<long, std::pair<double, int>> mean;
      for (index_t i = 0; i < set.owned_size(); ++i) {
        auto& [sum, count] = mean[row(i)];
        sum += value(i, c);
        ++count;
      }
      for (index_t i = 0; i < set.owned_size(); ++i) {
        const auto& [sum, count] = mean.at(row(i));
        worst = std::max(worst, std::abs(value(i, c) - sum / count) / scale);
      }
    }
  };
  check(m.soil, [&](index_t i, int c) { return m.soil_acc[i][c]; }, D);
  check(m.water, [&](index_t a, int c) { return m.water_acc[a][c]; }, D);
  check(m.soil, [&](index_t i, int) { return m.soil_drho[i]; }, 1);
  check(m.soil, [&](index_t i, int) { return m.soil_dn[i]; }, 1);
  check(m.water, [&](index_t a, int) { return m.water_drho[a]; }, 1);
  check(m.soil, [&](index_t i, int c) { return m.soil_dstress[i](c / 3, c % 3); }, 9);
  return worst;
}

template <int D, bool periodic_first>
double spread_of_layer() {
  const double side = D == 2 ? 4.0 : 1.6, height = D == 2 ? 2.0 : 1.2, dd = 0.2;
  auto m = layered_state<D>(side, height, dd);
  Vec<D, double> hi = Vec<D, double>::Constant(side);
  hi[D - 1] = height;
  std::array<bool, D> axes{};
  axes.fill(true);
  axes[D - 1] = false;
  PeriodicBox<D> periodic(Vec<D, double>::Zero(), hi, axes);
  MirrorWalls<D> walls(floor_and_ceiling<D>(height), Slip::free);
  if constexpr (periodic_first) {
    using B = Boundaries<PeriodicBox<D>, MirrorWalls<D>>;
    PaperMixtureStep<B> step{B(periodic, walls)};
    step.evaluate(m);
  } else {
    using B = Boundaries<MirrorWalls<D>, PeriodicBox<D>>;
    PaperMixtureStep<B> step{B(walls, periodic)};
    step.evaluate(m);
  }
  return row_spread(m, dd);
}

// The layer with the periodic box listed first is uniform along its rows; with the walls
// first (corner images missing) it is not.
template <int D>
void check_layer() {
  const double spread = spread_of_layer<D, true>();
  const double control = spread_of_layer<D, false>();
  INFO("largest departure from the row mean: " << spread << " (walls listed first: " << control << ")");
  CHECK(spread <= 1e-10);
  CHECK(control >= 1e-3);
}

}  // namespace

TEST_CASE("periodic axes beside ghost walls: a layered state stays uniform along the periodic axes",
          "[boundary][periodic]") {
  SECTION("2-D, periodic along x between a floor and a ceiling") { check_layer<2>(); }
  SECTION("3-D, periodic along x and y") { check_layer<3>(); }
}
