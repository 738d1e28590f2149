// Uses the installed package: SPH density summation on a 2-D lattice with the Wendland C2
// kernel over a cell list. Exits nonzero if the cell list misses or invents a neighbour
// (compared with an all-pairs sum) or the density of an interior particle is off.
#include <sphmix/sphmix.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

namespace {

int run() {
  using Vec2 = sphmix::Vec<2, double>;
  constexpr std::size_t n_side = 20;
  constexpr double dx = 0.01;              // particle spacing [m]
  constexpr double rho0 = 1000.0;          // reference density [kg/m³]
  constexpr double mass = rho0 * dx * dx;  // per unit depth [kg/m]

  std::vector<Vec2> x;
  for (std::size_t j = 0; j < n_side; ++j) {
    for (std::size_t i = 0; i < n_side; ++i) x.emplace_back(static_cast<double>(i) * dx, static_cast<double>(j) * dx);
  }

  const sphmix::WendlandC2<2> kernel(1.3 * dx);
  sphmix::CellList<2> cells(kernel.support_radius());
  cells.build(x);

  int failures = 0;
  double rho_centre = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    double rho_cells = 0.0;
    cells.for_each_neighbour(x[i],
                             [&](sphmix::index_t, const Vec2&, double r) { rho_cells += mass * kernel.value(r); });
    double rho_all = 0.0;
    for (const Vec2& xj : x) rho_all += mass * kernel.value((x[i] - xj).norm());
    if (std::abs(rho_cells - rho_all) > 1e-9 * rho0) {
      std::printf("particle %zu: cell-list density %.12g, all-pairs %.12g\n", i, rho_cells, rho_all);
      ++failures;
    }
    if (i == (n_side / 2) * n_side + n_side / 2) rho_centre = rho_cells;
  }
  // A full support on a regular lattice recovers ρ0 to well within 2 % for h = 1.3 dx.
  if (std::abs(rho_centre / rho0 - 1.0) > 0.02) {
    std::printf("interior density %.6g, expected about %.6g\n", rho_centre, rho0);
    ++failures;
  }
  std::printf("sphmix consumer: interior density %.6g kg/m^3, %d failure(s)\n", rho_centre, failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main() {
  try {
    return run();
  } catch (const std::exception& e) {
    std::printf("sphmix consumer: %s\n", e.what());
    return 1;
  }
}
