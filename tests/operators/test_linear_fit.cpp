// The weighted least-squares fit of operators/linear_fit.hpp: exact for linear fields from
// samples on one side of the point (where a weighted mean is off by the gradient times the
// samples' centroid offset), in 2-D and 3-D; the weighted mean where the samples lie on a line;
// 0 without samples.
#include <sphmix/operators/linear_fit.hpp>

#include <catch2/catch.hpp>

#include <random>

using namespace sphmix;

namespace {

template <int D>
void check_one_sided_linear() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec<D, double> g;
  for (int k = 0; k < D; ++k) g[k] = 1.0 + 0.5 * k;
  const double f0 = 3.25;
  LinearFitSums<D, double> s;
  for (int k = 0; k < 40; ++k) {
    Vec<D, double> d;
    for (int c = 0; c < D; ++c) d[c] = u(rng);
    d[D - 1] = 0.1 + std::abs(d[D - 1]);  // all samples on one side, as beside a wall
    const double w = 0.5 + 0.5 * (u(rng) + 1.0);
    s.add(w, f0 + g.dot(d), d);
  }
  Vec<D, double> grad = Vec<D, double>::Zero();
  const double fit = linear_fit_value(s, grad);
  CHECK(fit == Approx(f0).epsilon(1e-12));
  for (int c = 0; c < D; ++c) CHECK(grad[c] == Approx(g[c]).epsilon(1e-11));
  // The weighted mean is off by g·r̄, r̄ the centroid offset (at least 0.1 g_z here).
  const Vec<D, double> rm = s.r / s.w;
  CHECK(s.f / s.w == Approx(f0 + g.dot(rm)).epsilon(1e-12));
  CHECK(std::abs(s.f / s.w - f0) > 0.1 * g[D - 1]);
}

}  // namespace

TEST_CASE("linear fit: exact for a linear field sampled on one side, 2-D and 3-D") {
  check_one_sided_linear<2>();
  check_one_sided_linear<3>();
}

TEST_CASE("linear fit: samples on a line give the weighted mean and leave the gradient alone") {
  LinearFitSums<2, double> s;
  const double w[] = {1.0, 2.0, 3.0};
  const double f[] = {1.0, 4.0, 10.0};
  for (int k = 0; k < 3; ++k) s.add(w[k], f[k], Vec<2, double>(0.5 * (k + 1), 0.0));
  Vec<2, double> grad(7.0, -7.0);
  const double fit = linear_fit_value(s, grad);
  CHECK(fit == Approx((1.0 * 1 + 2.0 * 4 + 3.0 * 10) / 6.0));
  CHECK(grad == Vec<2, double>(7.0, -7.0));
  LinearFitSums<3, double> none;
  Vec<3, double> g3 = Vec<3, double>::Zero();
  CHECK(linear_fit_value(none, g3) == 0.0);
}
