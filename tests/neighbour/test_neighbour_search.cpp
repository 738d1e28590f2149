// The cell list visits exactly the brute-force neighbour sets: lattices and jittered random
// sets, 2-D and 3-D, within one set and across two, after moving and after reordering.
#include "lattice.hpp"

#include <sphmix/neighbour/brute_force.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/particles/particle_set.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <vector>

using namespace sphmix;
using sphmix::test::jittered_lattice;

namespace {

template <int D, class S>
std::vector<std::set<index_t>> neighbour_sets(const S& search, const std::vector<Vec<D, double>>& queries) {
  std::vector<std::set<index_t>> out(queries.size());
  for (index_t i = 0; i < queries.size(); ++i) {
    search.for_each_neighbour(queries[i], [&](index_t j, const Vec<D, double>& xij, double r) {
      // The callback's geometry must be consistent with the pair.
      REQUIRE(std::abs(xij.norm() - r) <= 1e-12);
      REQUIRE(r < search.radius());
      const bool inserted = out[i].insert(j).second;
      REQUIRE(inserted);  // each neighbour visited once
    });
  }
  return out;
}

template <int D>
void check_equal_to_brute_force(const std::vector<Vec<D, double>>& sources, const std::vector<Vec<D, double>>& queries,
                                double radius) {
  CellList<D> cells(radius);
  BruteForceSearch<D> brute(radius);
  cells.build(sources);
  brute.build(sources);
  const auto a = neighbour_sets<D>(cells, queries);
  const auto b = neighbour_sets<D>(brute, queries);
  std::size_t pairs = 0;
  for (index_t i = 0; i < queries.size(); ++i) {
    CHECK(a[i] == b[i]);
    pairs += b[i].size();
  }
  CHECK(pairs > queries.size());  // the test is not vacuous
}

template <int D>
void run_suite(int n_side) {
  const double dx = 0.5;
  const double radius = 2.4 * dx;  // support of Wendland C2 at h = 1.2 Δd

  SECTION("regular lattice, within one set") {
    const auto x = jittered_lattice<D>(n_side, dx, 0.0, 1);
    check_equal_to_brute_force<D>(x, x, radius);
  }
  SECTION("jittered random set, within one set") {
    const auto x = jittered_lattice<D>(n_side, dx, 0.45, 2);
    check_equal_to_brute_force<D>(x, x, radius);
  }
  SECTION("across two sets that overlap partly (soil to water, wall to fluid)") {
    const auto soil = jittered_lattice<D>(n_side, dx, 0.3, 3);
    const auto water = jittered_lattice<D>(n_side, dx, 0.3, 4, Vec<D, double>::Constant(0.37 * n_side * dx));
    check_equal_to_brute_force<D>(water, soil, radius);
    check_equal_to_brute_force<D>(soil, water, radius);
  }
  SECTION("after particles move") {
    auto x = jittered_lattice<D>(n_side, dx, 0.2, 5);
    std::mt19937 rng(6);
    std::normal_distribution<double> g(0.0, 0.4 * dx);
    for (auto& p : x)
      for (int d = 0; d < D; ++d) p[d] += g(rng);
    check_equal_to_brute_force<D>(x, x, radius);
  }
  SECTION("after spatial reordering of a particle set") {
    ParticleSet<D, double, field::Position> s;
    const auto x = jittered_lattice<D>(n_side, dx, 0.4, 8);
    std::vector<index_t> shuffle(x.size());
    std::iota(shuffle.begin(), shuffle.end(), index_t(0));
    std::shuffle(shuffle.begin(), shuffle.end(), std::mt19937(9));
    for (index_t k : shuffle) s.add(k, x[k]);
    CellList<D> cells(radius);
    cells.build(s.template get<field::Position>());
    s.permute(cells.order());
    check_equal_to_brute_force<D>(s.template get<field::Position>(), s.template get<field::Position>(), radius);
  }
  SECTION("queries far outside the box see nothing") {
    const auto x = jittered_lattice<D>(n_side, dx, 0.1, 10);
    CellList<D> cells(radius);
    cells.build(x);
    int visits = 0;
    cells.for_each_neighbour(Vec<D, double>::Constant(-100.0),
                             [&](index_t, const Vec<D, double>&, double) { ++visits; });
    cells.for_each_neighbour(Vec<D, double>::Constant(1e6), [&](index_t, const Vec<D, double>&, double) { ++visits; });
    CHECK(visits == 0);
  }
}

}  // namespace

TEST_CASE("cell list equals brute force in 2-D", "[neighbour]") { run_suite<2>(24); }
TEST_CASE("cell list equals brute force in 3-D", "[neighbour]") { run_suite<3>(9); }

TEST_CASE("cell list rejects non-finite positions and runaway boxes", "[neighbour]") {
  CellList<2> cells(1.0);
  std::vector<Vec<2, double>> x = {Vec<2, double>(0, 0), Vec<2, double>(std::nan(""), 0)};
  CHECK_THROWS_WITH(cells.build(x), Catch::Contains("particle 1 is not finite"));
  x[1] = Vec<2, double>(1e12, 0);
  CHECK_THROWS_WITH(cells.build(x), Catch::Contains("left the domain"));
}
