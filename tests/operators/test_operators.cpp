// SPH operators reproduce constant and linear fields: Shepard interpolation of constants
// everywhere, interpolation of linear fields in the interior of a lattice (by symmetry) and,
// with the linear correction, next to a truncated boundary; gradients of constants vanish
// everywhere; with the correction matrix, gradients of linear fields are exact everywhere.
#include <sphmix/kernel/wendland.hpp>
#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/operators/sph.hpp>

#include <catch2/catch.hpp>

#include <random>
#include <vector>

using namespace sphmix;

namespace {

template <int D>
struct Block {
  std::vector<Vec<D, double>> x;
  std::vector<double> volume;
  std::vector<bool> interior;  // full kernel support inside the block
};

// A block of n^D particles of spacing dx, optionally jittered; `interior` marks particles at
// least one support radius from every face.
template <int D>
Block<D> make_block(int n, double dx, double support, double jitter = 0.0) {
  Block<D> b;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  const int nz = D == 3 ? n : 1;
  const double len = (n - 1) * dx;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec<D, double> p;
        p[0] = i * dx;
        p[1] = j * dx;
        if constexpr (D == 3) p[2] = k * dx;
        bool in = true;
        for (int d = 0; d < D; ++d) in = in && p[d] >= support && p[d] <= len - support;
        for (int d = 0; d < D; ++d) p[d] += u(rng) * dx;
        b.x.push_back(p);
        b.volume.push_back(std::pow(dx, D));
        b.interior.push_back(in);
      }
  return b;
}

template <int D>
void check_operators(int n) {
  const double dx = 0.5;
  const WendlandC2<D> kernel(1.2 * dx);
  const auto b = make_block<D>(n, dx, kernel.support_radius());
  CellList<D> cells(kernel.support_radius());
  cells.build(b.x);
  const index_t np = b.x.size();
  REQUIRE(std::count(b.interior.begin(), b.interior.end(), true) > 0);

  Vec<D, double> slope;
  for (int d = 0; d < D; ++d) slope[d] = 0.7 + 0.9 * d;
  const double c0 = 3.25;
  std::vector<double> constant(np, c0), linear(np);
  std::vector<Vec<D, double>> vlinear(np);
  Mat<D, double> jac;
  for (int r = 0; r < D; ++r)
    for (int c = 0; c < D; ++c) jac(r, c) = 0.3 * (r + 1) - 0.2 * c;
  for (index_t i = 0; i < np; ++i) {
    linear[i] = c0 + slope.dot(b.x[i]);
    vlinear[i] = jac * b.x[i];
  }
  const std::vector<Mat<D, double>> none;
  const double tol = 1e-12;

  SECTION("Shepard interpolation of a constant is exact everywhere") {
    std::vector<double> out;
    interpolate(kernel, cells, b.x, b.volume, constant, out, Normalisation::shepard);
    for (index_t i = 0; i < np; ++i) CHECK(std::abs(out[i] - c0) <= tol * c0);
  }
  SECTION("interpolation of a linear field is exact in the interior; linear correction everywhere") {
    std::vector<double> shep, lin;
    interpolate(kernel, cells, b.x, b.volume, linear, shep, Normalisation::shepard);
    interpolate(kernel, cells, b.x, b.volume, linear, lin, Normalisation::linear);
    double worst_boundary_shepard = 0;
    for (index_t i = 0; i < np; ++i) {
      CHECK(std::abs(lin[i] - linear[i]) <= tol * 10);
      if (b.interior[i]) {
        CHECK(std::abs(shep[i] - linear[i]) <= tol * 10);
      } else {
        worst_boundary_shepard = std::max(worst_boundary_shepard, std::abs(shep[i] - linear[i]));
      }
    }
    // Without correction the truncated support biases the boundary values (so the check above
    // is meaningful).
    CHECK(worst_boundary_shepard > 1e-3);
  }
  SECTION("gradient of a constant vanishes everywhere, corrected or not") {
    std::vector<Mat<D, double>> corr;
    correction_matrices(kernel, cells, b.x, b.volume, corr);
    std::vector<Vec<D, double>> g0, g1;
    gradient(kernel, cells, b.x, constant, b.volume, constant, none, g0);
    gradient(kernel, cells, b.x, constant, b.volume, constant, corr, g1);
    for (index_t i = 0; i < np; ++i) {
      CHECK(g0[i].norm() == 0.0);
      CHECK(g1[i].norm() == 0.0);
    }
  }
  SECTION("corrected gradient and divergence of linear fields are exact everywhere") {
    std::vector<Mat<D, double>> corr;
    correction_matrices(kernel, cells, b.x, b.volume, corr);
    std::vector<Vec<D, double>> g, graw;
    std::vector<Mat<D, double>> jv;
    std::vector<double> div;
    gradient(kernel, cells, b.x, linear, b.volume, linear, corr, g);
    gradient(kernel, cells, b.x, linear, b.volume, linear, none, graw);
    gradient(kernel, cells, b.x, vlinear, b.volume, vlinear, corr, jv);
    divergence(kernel, cells, b.x, vlinear, b.volume, vlinear, corr, div);
    double lattice_moment = 0;
    {
      const int m = 4;  // 2h/Δd = 2.4 < 4
      for (int k = (D == 3 ? -m : 0); k <= (D == 3 ? m : 0); ++k)
        for (int j = -m; j <= m; ++j)
          for (int i = -m; i <= m; ++i) {
            const double r = dx * std::sqrt(double(i * i + j * j + k * k));
            lattice_moment -= std::pow(dx, D) * kernel.dW_dr(r) * r / D;
          }
    }
    CHECK(lattice_moment != 1.0);
    INFO("lattice moment " << lattice_moment);
    double worst_raw_boundary = 0;
    for (index_t i = 0; i < np; ++i) {
      CHECK((g[i] - slope).norm() <= tol * 10 * slope.norm());
      CHECK((jv[i] - jac).norm() <= tol * 10 * jac.norm());
      CHECK(std::abs(div[i] - jac.trace()) <= tol * 10 * jac.norm());
      if (b.interior[i]) {
        // Uncorrected, the interior gradient is the slope times the lattice kernel moment
        // c = (1/D) Σ_j V |W'(r_j)| r_j (1 in the continuum; about 0.964 for Wendland C2 at
        // h = 1.2 Δd in 2-D), to round-off.
        CHECK((graw[i] - lattice_moment * slope).norm() <= tol * 10 * slope.norm());
      } else {
        worst_raw_boundary = std::max(worst_raw_boundary, (graw[i] - slope).norm() / slope.norm());
      }
    }
    CHECK(worst_raw_boundary > 0.1);  // the truncated support really is truncated
  }
  SECTION("symmetric gradient terms are antisymmetric: the pair sum vanishes") {
    std::vector<double> mass(np), rho(np), f(np);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.5, 1.5);
    for (index_t i = 0; i < np; ++i) {
      rho[i] = 1000 * u(rng);
      mass[i] = rho[i] * b.volume[i];
      f[i] = 1e4 * u(rng);
    }
    std::vector<Vec<D, double>> g;
    symmetric_gradient(kernel, cells, b.x, mass, rho, f, g);
    // Σ_i V_i ∇f_i = Σ_i (m_i/ρ_i) ρ_i Σ_j ... = Σ_ij m_i m_j (..) ∇W_ij = 0 by antisymmetry.
    Vec<D, double> total = Vec<D, double>::Zero();
    double scale = 0;
    for (index_t i = 0; i < np; ++i) {
      total += mass[i] * g[i] / rho[i];
      scale += mass[i] * g[i].norm() / rho[i];
    }
    CHECK(total.norm() <= 1e-12 * scale);
  }
}

}  // namespace

TEST_CASE("operators reproduce constant and linear fields in 2-D", "[operators]") { check_operators<2>(24); }
TEST_CASE("operators reproduce constant and linear fields in 3-D", "[operators]") { check_operators<3>(11); }

TEST_CASE("correction also works on a jittered set", "[operators]") {
  const double dx = 0.5;
  const WendlandC2<2> kernel(1.2 * dx);
  const auto b = make_block<2>(20, dx, kernel.support_radius(), 0.2);
  CellList<2> cells(kernel.support_radius());
  cells.build(b.x);
  std::vector<Mat<2, double>> corr;
  correction_matrices(kernel, cells, b.x, b.volume, corr);
  std::vector<double> f(b.x.size());
  for (index_t i = 0; i < f.size(); ++i) f[i] = 2.0 - 1.5 * b.x[i][0] + 0.25 * b.x[i][1];
  std::vector<Vec<2, double>> g;
  gradient(kernel, cells, b.x, f, b.volume, f, corr, g);
  for (index_t i = 0; i < f.size(); ++i) CHECK((g[i] - Vec<2, double>(-1.5, 0.25)).norm() <= 1e-11);
}
