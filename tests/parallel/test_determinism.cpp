// A representative SPH sum (density summation plus a pressure-gradient force) is bit-for-bit
// the same with one thread and with two.
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/operators/sph.hpp>
#include <sphmix/parallel/for_each.hpp>

#include <catch2/catch.hpp>

#include <cstring>
#include <random>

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
  set_threads(2);
  const Result two = compute(x, m);
  REQUIRE(one.rho.size() == two.rho.size());
  CHECK(std::memcmp(one.rho.data(), two.rho.data(), one.rho.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(one.grad.data(), two.grad.data(), one.grad.size() * sizeof(Vec<2, double>)) == 0);
  // The sum is not trivially zero.
  CHECK(one.rho[7000] > 0.0);
}
