// Kernel properties: normalisation by quadrature, gradient against central finite differences,
// antisymmetry of the pair gradient, compact support; Wendland C2 and cubic spline, 2-D and 3-D.
#include <sphmix/kernel/cubic_spline.hpp>
#include <sphmix/kernel/wendland.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

namespace {

using sphmix::Vec;

// ∫ W dV by Gauss–Legendre quadrature on the radial profile: 2π ∫ W r dr (2-D) or
// 4π ∫ W r² dr (3-D). The kernels are piecewise polynomials, so splitting the interval at
// their breakpoints (every h/2) makes a 10-point rule exact up to round-off.
template <class K>
double radial_integral(const K& k) {
  static const double x[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244, 0.8650633666889845,
                              0.9739065285171717};
  static const double w[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                              0.0666713443086881};
  const double rmax = k.support_radius();
  const int pieces = 8;
  double sum = 0;
  for (int p = 0; p < pieces; ++p) {
    const double a = rmax * p / pieces;
    const double b = rmax * (p + 1) / pieces;
    const double mid = 0.5 * (a + b);
    const double half = 0.5 * (b - a);
    for (int q = 0; q < 5; ++q) {
      for (int s : {-1, 1}) {
        const double r = mid + s * half * x[q];
        const double shell = K::dim == 2 ? 2 * M_PI * r : 4 * M_PI * r * r;
        sum += half * w[q] * k.value(r) * shell;
      }
    }
  }
  return sum;
}

template <class K>
void check_kernel(const K& k) {
  constexpr int D = K::dim;
  const double h = k.h();

  SECTION("normalisation") { CHECK(std::abs(radial_integral(k) - 1.0) <= 1e-6); }

  SECTION("compact support") {
    CHECK(k.support_radius() == Approx(2 * h));
    CHECK(k.value(2 * h) == 0.0);
    CHECK(k.value(2.5 * h) == 0.0);
    CHECK(k.dW_dr(2 * h) == 0.0);
    CHECK(k.value(1.999 * h) > 0.0);
    CHECK(k.value(0) > k.value(0.5 * h));
  }

  SECTION("gradient matches central finite differences") {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    const double eps = 1e-6 * h;
    for (int trial = 0; trial < 200; ++trial) {
      Vec<D, double> x;
      for (int d = 0; d < D; ++d) x[d] = u(rng) * h;
      const double r = x.norm();
      if (r < 1e-3 * h || r > 1.99 * h) continue;
      const Vec<D, double> g = k.gradient(x, r);
      for (int d = 0; d < D; ++d) {
        Vec<D, double> xp = x, xm = x;
        xp[d] += eps;
        xm[d] -= eps;
        const double fd = (k.value(xp.norm()) - k.value(xm.norm())) / (2 * eps);
        // Scale: |∇W| ~ W(0)/h.
        CHECK(std::abs(g[d] - fd) <= 1e-6 * k.value(0) / h);
      }
    }
  }

  SECTION("pair gradient is antisymmetric and zero at r = 0") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 100; ++trial) {
      Vec<D, double> xij;
      for (int d = 0; d < D; ++d) xij[d] = u(rng) * h;
      const double r = xij.norm();
      const Vec<D, double> gij = k.gradient(xij, r);
      const Vec<D, double> gji = k.gradient(Vec<D, double>(-xij), r);
      CHECK((gij + gji).norm() == 0.0);
    }
    CHECK(k.gradient(Vec<D, double>::Zero(), 0.0).norm() == 0.0);
  }
}

}  // namespace

TEST_CASE("Wendland C2 2-D", "[kernel]") { check_kernel(sphmix::WendlandC2<2>(0.6)); }
TEST_CASE("Wendland C2 3-D", "[kernel]") { check_kernel(sphmix::WendlandC2<3>(0.6)); }
TEST_CASE("Cubic spline 2-D", "[kernel]") { check_kernel(sphmix::CubicSpline<2>(0.35)); }
TEST_CASE("Cubic spline 3-D", "[kernel]") { check_kernel(sphmix::CubicSpline<3>(0.35)); }

TEST_CASE("Wendland C2 normalisation constant is the paper's 7/(4 pi h^2)", "[kernel]") {
  const double h = 0.6;
  const sphmix::WendlandC2<2> k(h);
  CHECK(k.value(0) == Approx(7.0 / (4 * M_PI * h * h)).epsilon(1e-14));
  // Artificial-pressure exponent W(0)/W(Δd) with h = 1.2 Δd: physics.md quotes about 3.24.
  const double dd = h / 1.2;
  CHECK(k.value(0) / k.value(dd) == Approx(3.24).epsilon(0.01));
}

// The division-free forms the pair lists use must be the same function as value() and dW_dr():
// gradient_factor(r)·r = dW/dr, value_and_factor(r) = (W(r), gradient_factor(r)), at r = 0 too.
TEST_CASE("Wendland C2 gradient factor and fused evaluation agree with W and dW/dr", "[kernel]") {
  const sphmix::WendlandC2<2> w(0.6);
  const double h = w.h();
  for (int k = 0; k <= 240; ++k) {
    const double r = 2.0 * h * k / 200.0;  // runs past the support
    const auto [value, factor] = w.value_and_factor(r);
    CHECK(value == Approx(w.value(r)).epsilon(1e-12).margin(1e-15));
    CHECK(factor == Approx(w.gradient_factor(r)).epsilon(1e-12).margin(1e-15));
    CHECK(factor * r == Approx(w.dW_dr(r)).epsilon(1e-12).margin(1e-14));
  }
  // Own entry: x_ij = 0 gives a zero gradient with a finite factor.
  CHECK(std::isfinite(w.gradient_factor(0.0)));
  CHECK(w.gradient(sphmix::Vec<2, double>::Zero(), 0.0).norm() == 0.0);
  CHECK(w.value_and_factor(2.0 * h).w == 0.0);
  CHECK(w.value_and_factor(2.0 * h).f == 0.0);
}
