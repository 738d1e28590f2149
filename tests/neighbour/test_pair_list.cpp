// PairList against the kernel and the brute-force search it caches: the same neighbours, W and
// ∇W at |x_ij|, x_ij recomputed from the positions with the bits the kernel values were
// evaluated at, exact antisymmetry of ∇W within a phase, and Verlet refreshes that equal a
// fresh search wherever a pair is inside the support.
#include "lattice.hpp"

#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/brute_force.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/neighbour/pair_list.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace sphmix;

namespace {

template <int D>
std::vector<Vec<D, double>> lattice(int n_side, double dx, double jitter, unsigned seed, double shift = 0.0) {
  return test::jittered_lattice<D>(n_side, dx, jitter, seed, Vec<D, double>::Constant(shift * dx));
}

// A phase's list of itself.
template <int D>
PairList<D> self_list(const WendlandC2<D>& kernel, const std::vector<Vec<D, double>>& x) {
  CellList<D> cells(kernel.support_radius());
  cells.build(x);
  PairList<D> list;
  list.build(kernel, cells, x, x.size());
  return list;
}

// j → (w, f) of target i, from the list's own visit.
template <int D>
std::map<index_t, std::pair<double, double>> row(const PairList<D>& list, index_t i) {
  std::map<index_t, std::pair<double, double>> out;
  list.for_each(i, [&](const auto& p) { out[p.j] = {p.w, p.f}; });
  return out;
}

template <int D>
void check_against_kernel(double jitter) {
  const double dx = 0.1;
  const WendlandC2<D> kernel(1.2 * dx);
  const auto xs = lattice<D>(D == 2 ? 14 : 7, dx, jitter, 3);
  const auto xt = lattice<D>(D == 2 ? 13 : 6, dx, jitter, 4, 0.5);  // a second, offset set
  CellList<D> cells(kernel.support_radius());
  cells.build(xs);
  BruteForceSearch<D> brute(kernel.support_radius());
  brute.build(xs);
  PairList<D> list;
  list.build(kernel, cells, xt, xt.size());
  REQUIRE(list.targets() == xt.size());
  index_t total = 0;
  for (index_t i = 0; i < xt.size(); ++i) {
    std::set<index_t> expected;
    brute.for_each_neighbour(xt[i], [&](index_t j, const Vec<D, double>&, double) { expected.insert(j); });
    std::set<index_t> seen;
    list.for_each(i, xt, xs, [&](const auto& p) {
      REQUIRE(seen.insert(p.j).second);  // each neighbour once
      // x_ij is the subtraction itself, bit for bit.
      const Vec<D, double> d = xt[i] - xs[p.j];
      REQUIRE(p.xij == d);
      const double r = d.norm();
      REQUIRE(p.w == Approx(kernel.value(r)).epsilon(1e-12).margin(1e-300));
      const Vec<D, double> g = kernel.dW_dr(r) / r * d;
      REQUIRE((p.grad() - g).norm() <= 1e-12 * g.norm());
    });
    REQUIRE(seen == expected);
    total += expected.size();
  }
  REQUIRE(list.size() == total);
  REQUIRE(total > 0);
}

}  // namespace

TEST_CASE("pair lists hold the brute-force neighbours with the kernel's W and grad W", "[pairs]") {
  check_against_kernel<2>(0.0);
  check_against_kernel<2>(0.3);
  check_against_kernel<3>(0.3);
}

TEST_CASE("a pair is stored as its index and kernel values only", "[pairs]") {
  // x_ij is recomputed from the positions, so a pair is 24 bytes in either dimension.
  STATIC_REQUIRE(sizeof(PairList<2>::Pair) == sizeof(index_t) + 2 * sizeof(double));
  STATIC_REQUIRE(sizeof(PairList<3>::Pair) == sizeof(index_t) + 2 * sizeof(double));
  const double dx = 0.1;
  const WendlandC2<2> kernel(1.2 * dx);
  const auto x = lattice<2>(10, dx, 0.2, 7);
  const PairList<2> list = self_list(kernel, x);
  REQUIRE(list.memory_bytes() >= list.size() * sizeof(PairList<2>::Pair));
  REQUIRE(list.memory_bytes() < (list.size() + 64) * sizeof(PairList<2>::Pair) + (x.size() + 64) * sizeof(index_t));
}

TEST_CASE("within one set the kernel gradient is exactly antisymmetric", "[pairs]") {
  // ∇_i W_ij = −∇_j W_ji to the bit: x_ji = −x_ij exactly and |x_ji|² has the same bits, so
  // pair forces cancel and momentum is conserved to round-off of the sums only.
  const double dx = 0.1;
  const WendlandC2<2> kernel(1.3 * dx);
  const auto x = lattice<2>(12, dx, 0.35, 11);
  const PairList<2> list = self_list(kernel, x);
  std::map<std::pair<index_t, index_t>, Vec<2, double>> grad;
  for (index_t i = 0; i < x.size(); ++i) list.for_each(i, x, x, [&](const auto& p) { grad[{i, p.j}] = p.grad(); });
  index_t checked = 0;
  for (const auto& [ij, g] : grad) {
    const auto back = grad.find({ij.second, ij.first});
    REQUIRE(back != grad.end());
    REQUIRE(back->second == Vec<2, double>(-g));
    ++checked;
  }
  REQUIRE(checked == list.size());
}

TEST_CASE("on a regular lattice the interior kernel gradient sums cancel", "[pairs]") {
  // Σ_j ∇_i W_ij = 0 at a particle whose support holds a full, point-symmetric lattice: the
  // pairs cancel two by two (x_ij and −x_ij), so the sum is zero to the rounding of the sum.
  const double dx = 0.1;
  const WendlandC2<2> kernel(1.2 * dx);
  const int n = 15;
  const auto x = lattice<2>(n, dx, 0.0, 1);
  const PairList<2> list = self_list(kernel, x);
  const index_t centre = static_cast<index_t>((n / 2) * n + n / 2);
  Vec<2, double> sum = Vec<2, double>::Zero();
  double scale = 0.0;
  list.for_each(centre, x, x, [&](const auto& p) {
    sum += p.grad();
    scale += p.grad().norm();
  });
  REQUIRE(scale > 0.0);
  REQUIRE(sum.norm() <= 64 * std::numeric_limits<double>::epsilon() * scale);
}

TEST_CASE("a Verlet refresh equals a fresh search inside the support", "[pairs]") {
  const double dx = 0.1;
  const WendlandC2<2> kernel(1.2 * dx);
  const double skin = 0.3 * dx;
  auto xs = lattice<2>(12, dx, 0.2, 5);
  auto xt = lattice<2>(11, dx, 0.2, 6, 0.5);
  CellList<2> wide(kernel.support_radius() + skin);
  wide.build(xs);
  PairList<2> list;
  list.build(kernel, wide, xt, xt.size());

  SECTION("at the positions of the build, the same bits") {
    PairList<2> again = list;
    again.refresh(kernel, xt, xs);
    for (index_t i = 0; i < xt.size(); ++i) REQUIRE(row(again, i) == row(list, i));
  }
  SECTION("after moves of less than half the skin each") {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-0.24 * skin, 0.24 * skin);  // |move| < skin/2 in 2-D
    for (auto& p : xs) p += Vec<2, double>(u(rng), u(rng));
    for (auto& p : xt) p += Vec<2, double>(u(rng), u(rng));
    list.refresh(kernel, xt, xs);
    CellList<2> exact(kernel.support_radius());
    exact.build(xs);
    PairList<2> fresh;
    fresh.build(kernel, exact, xt, xt.size());
    index_t outside = 0;
    for (index_t i = 0; i < xt.size(); ++i) {
      const auto want = row(fresh, i);
      auto got = row(list, i);
      // The pairs that left the support are kept with W = 0 and ∇W = 0.
      for (auto it = got.begin(); it != got.end();) {
        if (!want.count(it->first)) {
          REQUIRE(it->second == std::pair<double, double>{0.0, 0.0});
          it = got.erase(it);
          ++outside;
        } else {
          ++it;
        }
      }
      REQUIRE(got == want);
    }
    REQUIRE(outside > 0);  // the wide search did keep pairs beyond the support
  }
}
