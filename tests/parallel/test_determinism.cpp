// A representative SPH sum (density summation plus a pressure-gradient force) is bit-for-bit
// the same with one thread and with two.
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/operators/sph.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <random>
#include <type_traits>

using namespace sphmix;

namespace {
struct Result {
  std::vector<double> rho;
  std::vector<Vec<2, double>> grad;
};

Result compute(const std::vector<Vec<2, double>>& x, const std::vector<double>& m) {
  const WendlandC2<2> kernel(0.6);
  CellList<2> cells(kernel.support_radius());
  cells.build(x);
  Result r;
  std::vector<double> ones(x.size(), 1.0);
  interpolate(kernel, cells, x, m, ones, r.rho, Normalisation::none);  // ρ_i = Σ m_j W_ij
  std::vector<double> p(x.size());
  for (index_t i = 0; i < x.size(); ++i) p[i] = 1e5 * (std::pow(r.rho[i] / 1000.0, 7) - 1.0);
  symmetric_gradient(kernel, cells, x, m, r.rho, p, r.grad);
  return r;
}
}  // namespace

TEST_CASE("SPH sums are bit-identical for 1 and 2 threads", "[parallel]") {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<Vec<2, double>> x;
  std::vector<double> m;
  for (int j = 0; j < 120; ++j)
    for (int i = 0; i < 120; ++i) {
      x.emplace_back(0.5 * (i + u(rng)), 0.5 * (j + u(rng)));
      m.push_back(250.0 * (1.0 + u(rng)));
    }
  set_threads(1);
  const Result one = compute(x, m);
  set_threads(2, Oversubscribe::yes);
  const Result two = compute(x, m);
  REQUIRE(one.rho.size() == two.rho.size());
  CHECK(std::memcmp(one.rho.data(), two.rho.data(), one.rho.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(one.grad.data(), two.grad.data(), one.grad.size() * sizeof(Vec<2, double>)) == 0);
  // The sum is not trivially zero.
  CHECK(one.rho[7000] > 0.0);
}

// ---- the full paper step ---------------------------------------------------------------------
// Every term, the ghost walls and the servo plate (the consolidation example's assembly), a
// few steps from the loaded start: positions, velocities, densities, porosities, stresses,
// pressures and the plate's state must be bit-for-bit the same on one and on two threads.
#include <sphmix/scenario/consolidation_setup.hpp>

namespace {
struct PaperRun {
  ConsolidationMixture m;
  Plate<2>::State plate;
};

// Every column of two particle sets, compared as raw bytes in tag order.
template <class Set>
bool same_columns(const Set& a, const Set& b) {
  if (a.size() != b.size() || a.owned_size() != b.owned_size()) return false;
  std::vector<std::pair<const void*, std::size_t>> cols_a, cols_b;
  auto collect = [](std::vector<std::pair<const void*, std::size_t>>& out) {
    return [&out](auto, const auto& c) {
      using V = typename std::remove_reference_t<decltype(c)>::value_type;
      out.emplace_back(c.data(), c.size() * sizeof(V));
    };
  };
  a.for_each_field(collect(cols_a));
  b.for_each_field(collect(cols_b));
  bool same = cols_a.size() == cols_b.size();
  for (std::size_t k = 0; same && k < cols_a.size(); ++k) {
    same = cols_a[k].second == cols_b[k].second && std::memcmp(cols_a[k].first, cols_b[k].first, cols_a[k].second) == 0;
  }
  return same;
}

PaperRun run_paper_steps(int threads, int steps) {
  set_threads(threads, Oversubscribe::yes);
  ConsolidationScenario s;  // the paper's case: 800 + 800 particles
  ConsolidationMixture m = make_consolidation_mixture(s);
  const double dt = consolidation_time_step(s, m).dt;
  ConsolidationStep step = make_consolidation_step(s, dt);
  for (int k = 0; k < steps; ++k) step.step(m, dt);
  set_threads(1);
  return {std::move(m), consolidation_plate(step).state()};
}
}  // namespace

TEST_CASE("The full paper step is bit-identical for 1 and 2 threads", "[parallel][physics]") {
  const int steps = 8;
  const PaperRun one = run_paper_steps(1, steps);
  const PaperRun two = run_paper_steps(2, steps);
  CHECK(same_columns(one.m.soil, two.m.soil));
  CHECK(same_columns(one.m.water, two.m.water));
  CHECK(one.m.time == two.m.time);
  CHECK(one.plate.point == two.plate.point);
  CHECK(one.plate.stress == two.plate.stress);
  CHECK(one.plate.reaction == two.plate.reaction);
  REQUIRE(one.plate.soil_contact.size() == two.plate.soil_contact.size());
  for (std::size_t k = 0; k < one.plate.soil_contact.size(); ++k) {
    CHECK(one.plate.soil_contact[k].first == two.plate.soil_contact[k].first);
    CHECK(one.plate.soil_contact[k].second == two.plate.soil_contact[k].second);
  }
  // The steps did something: the plate measures a stress (the loading transient's, of either
  // sign this early), and the soil has moved and is stressed.
  CHECK(one.plate.stress != 0.0);
  double vmax = 0.0, smax = 0.0;
  for (const auto& v : one.m.soil.get<field::Velocity>()) vmax = std::max(vmax, v.norm());
  for (const auto& st : one.m.soil.get<field::EffectiveStress>()) smax = std::max(smax, st.cwiseAbs().maxCoeff());
  CHECK(vmax > 0.0);
  CHECK(smax > 0.0);
}

TEST_CASE("A cell list built in parallel chunks is the one built serially", "[parallel]") {
  // 50 000 particles: more than two of CellList's 16 384-particle chunks, so with two threads
  // the bounding box, the cell counts and the scatter run one chunk per thread.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<Vec<2, double>> x;
  for (int j = 0; j < 250; ++j)
    for (int i = 0; i < 200; ++i) x.emplace_back(0.5 * (i + u(rng)), 0.5 * (j + u(rng)));
  std::shuffle(x.begin(), x.end(), rng);  // so that the chunks' particles share cells
  const double radius = 1.2;
  set_threads(1);
  CellList<2> one(radius);
  one.build(x);
  set_threads(2, Oversubscribe::yes);
  CellList<2> two(radius);
  two.build(x);
  REQUIRE(one.order().size() == x.size());
  CHECK(one.order() == two.order());
  for (index_t i = 0; i < x.size(); ++i) REQUIRE(one.cell_index(i) == two.cell_index(i));
  // Neighbours, in visiting order, of every 97th particle.
  for (index_t i = 0; i < x.size(); i += 97) {
    std::vector<index_t> a, b;
    one.for_each_neighbour(x[i], [&a](index_t j, const Vec<2, double>&, double) { a.push_back(j); });
    two.for_each_neighbour(x[i], [&b](index_t j, const Vec<2, double>&, double) { b.push_back(j); });
    REQUIRE(a == b);
    REQUIRE(a.size() > 5);
  }
  set_threads(1);
}

TEST_CASE("parallel_max is the largest non-NaN value for any thread count", "[parallel]") {
  std::vector<double> v(100000);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& x : v) x = u(rng);
  v[77777] = 2.5;
  v[12] = std::numeric_limits<double>::quiet_NaN();
  for (int t : {1, 2}) {
    set_threads(t, Oversubscribe::yes);
    CHECK(parallel_max(v.size(), 0.0, [&](index_t i) { return v[i]; }) == 2.5);
    CHECK(parallel_max(index_t(0), -1.0, [&](index_t i) { return v[i]; }) == -1.0);
  }
  set_threads(1);
}
