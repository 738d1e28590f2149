// Spatial order (neighbour/spatial_order.hpp) and the stepping policy's sorting: the order is
// the cell list's (row-major cells, stable within a cell); sorting the paper's mixture between
// steps changes its evolution only by round-off, and the plate's contact rows follow the
// particles.
#include <sphmix/neighbour/spatial_order.hpp>
#include <sphmix/scenario/consolidation_setup.hpp>
#include <sphmix/scenario/mandel.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>

using namespace sphmix;
using V2 = Vec<2, double>;

TEST_CASE("spatial_order puts particles in the cell list's order", "[neighbour][order]") {
  // A 4 × 4 grid of unit spacing, numbered column by column (y fastest), cells of edge 0.999
  // (counted from the lowest point, so each point has a cell of its own, away from its
  // faces). Cell order is row by row, x fastest: (0,0) (1,0) (2,0) (3,0) (0,1) …, so new
  // particle 4j + i is the old particle 4i + j.
  std::vector<V2> x;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) x.emplace_back(i + 0.5, j + 0.5);
  const double cell = 0.999;
  const std::vector<index_t> order = spatial_order(x, x.size(), cell);
  REQUIRE(order.size() == 16);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) CHECK(order[index_t(4 * j + i)] == index_t(4 * i + j));
  // Column by column, the cell index (i + 4j) grows along a column and steps back from the
  // top of one column to the foot of the next: 3 of the 15 steps.
  CHECK(spatial_disorder(x, x.size(), cell) == Approx(3.0 / 15.0));
}

TEST_CASE("spatial_order is a stable permutation that spatial_disorder scores", "[neighbour][order]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // A row-major lattice (as the scenarios generate), numbered at random.
  const int nx = 60, ny = 30;
  const double dd = 0.5, cell = 2.64 * dd;
  std::vector<V2> lattice;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) lattice.emplace_back(dd * (i + 0.5), dd * (j + 0.5));
  // Row-major numbering: consecutive particles step back to an earlier cell only at the end
  // of a lattice row whose successor lies in the same row of cells (x wraps to the first
  // cell; cells of edge `cell` from the lowest particle).
  int wraps = 0;
  for (int j = 0; j + 1 < ny; ++j) wraps += std::floor(j * dd / cell) == std::floor((j + 1) * dd / cell) ? 1 : 0;
  CHECK(wraps > 0);
  CHECK(spatial_disorder(lattice, lattice.size(), cell) == Approx(double(wraps) / double(nx * ny - 1)));

  std::vector<index_t> shuffle(lattice.size());
  std::iota(shuffle.begin(), shuffle.end(), index_t(0));
  std::shuffle(shuffle.begin(), shuffle.end(), rng);
  std::vector<V2> x;
  for (index_t k : shuffle) x.push_back(lattice[k]);
  // A random order steps back about half the time (between two different cells).
  const double random_disorder = spatial_disorder(x, x.size(), cell);
  CHECK(random_disorder > 0.4);
  CHECK(random_disorder < 0.55);

  const std::vector<index_t> order = spatial_order(x, x.size(), cell);
  std::vector<index_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<index_t> identity(x.size());
  std::iota(identity.begin(), identity.end(), index_t(0));
  REQUIRE(sorted == identity);  // a permutation
  std::vector<V2> y;
  for (index_t k : order) y.push_back(x[k]);
  CHECK(spatial_disorder(y, y.size(), cell) == 0.0);
  // Stable: within a cell the previous order is kept, so a sorted set sorts to itself.
  CHECK(spatial_order(y, y.size(), cell) == identity);
  // Particles of one cell keep their relative order: positions in the same cell appear in
  // increasing old index. (Cells are counted from the lower corner of the positions.)
  const V2 lo(0.5 * dd, 0.5 * dd);
  const auto cell_of = [&](const V2& p) {
    return std::make_pair(std::floor((p[0] - lo[0]) / cell), std::floor((p[1] - lo[1]) / cell));
  };
  std::map<std::pair<double, double>, index_t> last;
  bool stable = true;
  for (index_t k : order) {
    const auto c = cell_of(x[k]);
    const auto it = last.find(c);
    if (it != last.end() && it->second > k) stable = false;
    last[c] = k;
  }
  CHECK(stable);
  // inverse_order: new_index[old].
  const std::vector<index_t> inv = inverse_order(order);
  for (index_t k = 0; k < order.size(); ++k) CHECK(inv[order[k]] == k);
}

TEST_CASE("spatial_order works in 3-D and rejects bad input", "[neighbour][order]") {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 5.0);
  std::vector<Vec<3, double>> x(2000);
  for (auto& p : x) p = Vec<3, double>(u(rng), u(rng), u(rng));
  const std::vector<index_t> order = spatial_order(x, x.size(), 0.7);
  std::vector<Vec<3, double>> y;
  for (index_t k : order) y.push_back(x[k]);
  CHECK(spatial_disorder(x, x.size(), 0.7) > 0.4);
  CHECK(spatial_disorder(y, y.size(), 0.7) == 0.0);
  // Only the first `count` are ordered.
  CHECK(spatial_order(x, 10, 0.7).size() == 10);

  CHECK_THROWS_WITH(spatial_order(x, x.size(), 0.0), Catch::Contains("cell size must be positive"));
  CHECK_THROWS_WITH(spatial_order(x, x.size() + 1, 0.7), Catch::Contains("count exceeds"));
  x[17][1] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(spatial_order(x, x.size(), 0.7), Catch::Contains("particle 17 is not finite"));
  CHECK_THROWS_WITH(spatial_disorder(x, x.size(), 0.7), Catch::Contains("particle 17 is not finite"));
}

namespace {
// The fields of a set by global id.
template <class Set>
std::map<global_id_t, index_t> by_id(const Set& s) {
  std::map<global_id_t, index_t> out;
  for (index_t i = 0; i < s.owned_size(); ++i) out[s.template get<field::GlobalId>(i)] = i;
  return out;
}

// Largest difference between two runs' owned fields, matched by global id, relative to the
// field's largest magnitude.
template <class Set>
double relative_difference(const Set& a, const Set& b) {
  const auto ia = by_id(a), ib = by_id(b);
  REQUIRE(ia.size() == ib.size());
  double worst = 0.0;
  auto compare = [&](const auto& fa, const auto& fb) {
    double scale = 0.0, diff = 0.0;
    for (const auto& [id, i] : ia) {
      const index_t j = ib.at(id);
      const auto d = fa[i] - fb[j];
      if constexpr (std::is_arithmetic_v<std::decay_t<decltype(d)>>) {
        scale = std::max(scale, std::abs(double(fa[i])));
        diff = std::max(diff, std::abs(double(d)));
      } else {
        scale = std::max(scale, double(fa[i].cwiseAbs().maxCoeff()));
        diff = std::max(diff, double(d.cwiseAbs().maxCoeff()));
      }
    }
    if (scale > 0) worst = std::max(worst, diff / scale);
  };
  compare(a.template get<field::Position>(), b.template get<field::Position>());
  compare(a.template get<field::Velocity>(), b.template get<field::Velocity>());
  compare(a.template get<field::Density>(), b.template get<field::Density>());
  compare(a.template get<field::Porosity>(), b.template get<field::Porosity>());
  return worst;
}
}  // namespace

TEST_CASE("Sorting the paper's mixture between steps changes it only by round-off", "[neighbour][order][physics]") {
  set_threads(1);
  const ConsolidationScenario s;
  ConsolidationMixture ref = make_consolidation_mixture(s);
  const double dt = consolidation_time_step(s, ref).dt;
  ConsolidationStep ref_step = make_consolidation_step(s, dt);
  ConsolidationMixture m = ref;
  ConsolidationStep step = make_consolidation_step(s, dt);

  // Number the second run at random (a permutation of both phases, done by hand).
  std::mt19937 rng(11);
  auto shuffled = [&rng](index_t n) {
    std::vector<index_t> o(n);
    std::iota(o.begin(), o.end(), index_t(0));
    std::shuffle(o.begin(), o.end(), rng);
    return o;
  };
  m.reorder(shuffled(m.soil.owned_size()), shuffled(m.water.owned_size()));
  const double cell = m.kernel.support_radius() + m.skin;
  CHECK(spatial_disorder(m.soil.get<field::Position>(), m.soil.owned_size(), cell) > 0.4);

  // Run both into the loading, to the first step after which the plate holds contact rows
  // (it touches the soil from the first steps on), then sort the second between two steps
  // and run both on.
  const auto& plate = consolidation_plate(step);
  int before = 0;
  do {
    ref_step.step(ref, dt);
    step.step(m, dt);
    ++before;
  } while (plate.state().soil_contact.empty() && before < 50);
  // The rows as (particle id, Δv/Δt) before the sort.
  const auto& ids = m.soil.get<field::GlobalId>();
  std::map<global_id_t, Vec<2, double>> rows;
  for (const auto& [i, a] : plate.state().soil_contact) rows[ids[i]] = a;
  REQUIRE(!rows.empty());

  step.sort_particles(m);
  CHECK(step.sorts() == 1);
  CHECK(!step.rates_cached());
  CHECK(spatial_disorder(m.soil.get<field::Position>(), m.soil.owned_size(), cell) == 0.0);
  CHECK(spatial_disorder(m.water.get<field::Position>(), m.water.owned_size(), cell) == 0.0);
  // The contact rows follow their particles.
  const auto& ids_after = m.soil.get<field::GlobalId>();
  std::map<global_id_t, Vec<2, double>> rows_after;
  for (const auto& [i, a] : plate.state().soil_contact) rows_after[ids_after[i]] = a;
  CHECK(rows_after == rows);

  // The reference gets the same fresh evaluation the sort forces (velocity Verlet's cached
  // rates are dropped), so that the two differ by the order of their sums alone.
  ref_step.invalidate();
  for (int k = 0; k < 12; ++k) {
    ref_step.step(ref, dt);
    step.step(m, dt);
  }
  // Sums in another order differ in their last bits: relative 1e-16 per operation, some
  // 1e-14 for a neighbour sum. The loading transient amplifies such differences (the plate's
  // contact is decided particle by particle; over a few hundred steps they grow to the size
  // of the transient itself), so the runs are compared early, a dozen steps after the sort,
  // with room for a 1e5-fold growth; a row or a particle mixed up by the reorder would differ
  // by the size of the motion itself.
  CHECK(relative_difference(ref.soil, m.soil) < 1e-9);
  CHECK(relative_difference(ref.water, m.water) < 1e-9);
  // And the run moved: the difference is not zero because nothing happened.
  double vmax = 0.0;
  for (const auto& v : m.soil.get<field::Velocity>()) vmax = std::max(vmax, v.norm());
  CHECK(vmax > 0.0);
}

TEST_CASE("sort_threshold sorts a disordered mixture and leaves a lattice alone", "[neighbour][order]") {
  set_threads(1);
  const ConsolidationScenario s;
  ConsolidationMixture m = make_consolidation_mixture(s);
  const double dt = consolidation_time_step(s, m).dt;
  ConsolidationStep step = make_consolidation_step(s, dt);
  step.sort_threshold = 0.1;
  step.step(m, dt);
  CHECK(step.sorts() == 0);  // the generated lattice is row by row: ≈ 2 % disorder
  std::vector<index_t> reversed(m.water.owned_size());
  std::iota(reversed.rbegin(), reversed.rend(), index_t(0));
  std::vector<index_t> same(m.soil.owned_size());
  std::iota(same.begin(), same.end(), index_t(0));
  m.reorder(same, reversed);
  step.invalidate();
  const double cell = m.kernel.support_radius() + m.skin;
  // Reversed, a row-major lattice steps back to an earlier cell at every cell boundary along
  // a row (cells of 2.64 Δd: more than one step in three).
  CHECK(spatial_disorder(m.water.get<field::Position>(), m.water.owned_size(), cell) > 1.0 / 3.0);
  step.step(m, dt);
  CHECK(step.sorts() == 1);
  CHECK(spatial_disorder(m.water.get<field::Position>(), m.water.owned_size(), cell) < 0.1);
  step.step(m, dt);
  CHECK(step.sorts() == 1);
}

TEST_CASE("Mixture::reorder rejects what is not a permutation", "[neighbour][order]") {
  const ConsolidationScenario s;
  ConsolidationMixture m = make_consolidation_mixture(s);
  std::vector<index_t> soil(m.soil.owned_size()), water(m.water.owned_size());
  std::iota(soil.begin(), soil.end(), index_t(0));
  std::iota(water.begin(), water.end(), index_t(0));
  const index_t water_before = m.water.owned_size();
  std::vector<index_t> dup = soil;
  dup[5] = dup[6];
  CHECK_THROWS_WITH(m.reorder(dup, water), Catch::Contains("soil order is not a permutation"));
  water.pop_back();
  CHECK_THROWS_WITH(m.reorder(soil, water), Catch::Contains("the orders list"));
  CHECK(m.water.owned_size() == water_before);  // nothing was changed
  CHECK(m.soil.owned_size() == soil.size());
}

// The phase-only walls of Mandel's strip carry their plates' contact rows through a sort as the
// consolidation box does: each row stays with the particle (by id) it was made for.
TEST_CASE("A sort carries the phase ghost box's plate rows with their particles", "[neighbour][order]") {
  set_threads(1);
  const MandelCase c;
  const ConsolidationScenario& s = c.base;
  using V = Vec<2, double>;
  StandardMixture<2> m = make_saturated_box<2>(s, V::Zero(), V(s.geometry.width, s.geometry.height));
  auto step = make_paper_step<Midpoint>(make_mandel_boundaries(s, 1e-4, c.smooth_ramp), s);
  const double dt = step.time_step(m).dt;
  auto& box = std::get<0>(step.boundaries().handlers);
  const Plate<2>& plate = box.plates()[0];
  int steps = 0;
  while (plate.state().soil_contact.empty() && steps < 200) {
    step.step(m, dt);
    ++steps;
  }
  REQUIRE(!plate.state().soil_contact.empty());
  const auto& ids = m.soil.get<field::GlobalId>();
  std::map<global_id_t, Vec<2, double>> rows;
  for (const auto& [i, a] : plate.state().soil_contact) rows[ids[i]] = a;
  // Reverse both phases by hand (a reversal is its own inverse: new_index = order), then let
  // the policy sort them back.
  std::vector<index_t> soil(m.soil.owned_size()), water(m.water.owned_size());
  std::iota(soil.rbegin(), soil.rend(), index_t(0));
  std::iota(water.rbegin(), water.rend(), index_t(0));
  m.reorder(soil, water);
  box.on_reorder(m, soil, water);
  step.sort_particles(m);
  CHECK(step.sorts() == 1);
  const auto& ids_after = m.soil.get<field::GlobalId>();
  std::map<global_id_t, Vec<2, double>> rows_after;
  for (const auto& [i, a] : plate.state().soil_contact) rows_after[ids_after[i]] = a;
  CHECK(rows_after == rows);
}
