// Mandel's problem (verification/mandel.hpp): the series against its limits, the known
// Mandel–Cryer overshoot, and an independent finite-difference solution of the same plane-strain
// poroelastic problem written from the field equations (below), not from the series.
#include <sphmix/verification/mandel.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using sphmix::verification::LoadHistory;
using sphmix::verification::Mandel;

namespace {

// The paper's skeleton and water (λ, G, K_f = ρ̃ c_f², n, k, γ_w).
constexpr double kLambda = 5.583e6, kShear = 8.375e6, kFluid = 1000.0 * 97.5 * 97.5, kPorosity = 0.33;
constexpr double kConductivity = 0.01, kWaterUnitWeight = 9810.0;

/// Finite differences for Mandel's strip 0 ≤ x ≤ a (symmetric about x = 0), from the field
/// equations with incompressible grains (σ′ = σ + p I, tension positive):
///  - σ_xx = 0 everywhere (free sides, equilibrium), ε_yy = ε(t) uniform (rigid plates), so
///    ε_xx = (p − λε)/(λ + 2G) and σ_yy = E′ε − βp with E′ = 4G(λ + G)/(λ + 2G), β = 2G/(λ + 2G);
///  - the plates carry the load: (1/a)∫σ_yy dx = −σ, so ε = (βp̄ − σ)/E′;
///  - fluid mass: ∂/∂t[S p + β ε] = κ ∂²p/∂x², S = 1/(λ + 2G) + n/K_f, κ = k/γ_w
///    (ζ = ε_v + p/M_b with ε_v = p/(λ + 2G) + βε).
/// Backward Euler; the rank-one coupling through p̄ by Sherman–Morrison on the tridiagonal
/// system. Starts from the undrained state (ζ = 0, uniform p). Returns p at the requested
/// node fractions (row: the time reached, then p per unit σ at each fraction).
struct MandelFd {
  double a, lambda, g, kf, n, kappa;
  int nodes = 400;

  [[nodiscard]] double beta() const { return 2 * g / (lambda + 2 * g); }
  [[nodiscard]] double eprime() const { return 4 * g * (lambda + g) / (lambda + 2 * g); }
  [[nodiscard]] double storage() const { return 1 / (lambda + 2 * g) + n / kf; }
  /// Undrained pressure per unit σ: S p + β ε = 0 with ε = (βp − σ)/E′.
  [[nodiscard]] double undrained() const { return beta() / (eprime() * storage() + beta() * beta()); }

  [[nodiscard]] std::vector<std::vector<double>> run(const std::vector<double>& times,
                                                     const std::vector<double>& fractions, double dt) const {
    const int nn = nodes;  // unknowns p_0 … p_{N−1}; p_N = 0
    const double h = a / nn, s = storage(), b = beta(), ep = eprime();
    std::vector<double> p(nn, undrained());
    auto mean = [&](const std::vector<double>& q) {  // trapezoid with p_N = 0, over a
      double sum = 0.5 * q[0];
      for (int j = 1; j < nn; ++j) sum += q[j];
      return sum * h / a;
    };
    double eps = (b * mean(p) - 1.0) / ep;
    const double r = dt * kappa / (h * h);
    // Thomas algorithm for (S I − Δt κ D) y = rhs, D with the mirror at x = 0.
    auto solve = [&](std::vector<double> rhs) {
      std::vector<double> cp(nn), dp(nn);
      for (int j = 0; j < nn; ++j) {
        const double lower = j == 0 ? 0.0 : -r;
        const double upper = j == 0 ? -2 * r : (j == nn - 1 ? 0.0 : -r);
        const double diag = s + 2 * r;
        const double den = diag - (j == 0 ? 0.0 : lower * cp[j - 1]);
        cp[j] = upper / den;
        dp[j] = (rhs[j] - (j == 0 ? 0.0 : lower * dp[j - 1])) / den;
      }
      for (int j = nn - 2; j >= 0; --j) dp[j] -= cp[j] * dp[j + 1];
      return dp;
    };
    const std::vector<double> z = solve(std::vector<double>(nn, b * b / ep));
    const double vz = mean(z);
    std::vector<std::vector<double>> out;
    double t = 0;
    for (double target : times) {
      // Whole steps only (the matrix is factored for one Δt): the sample is taken at the step
      // end nearest to the target, and that time is returned first in the row.
      while (t < target - 0.5 * dt) {
        std::vector<double> rhs(nn);
        for (int j = 0; j < nn; ++j) rhs[j] = s * p[j] + b * eps + b / ep;
        const std::vector<double> y = solve(rhs);
        const double corr = mean(y) / (1 + vz);
        for (int j = 0; j < nn; ++j) p[j] = y[j] - z[j] * corr;
        eps = (b * mean(p) - 1.0) / ep;
        t += dt;
      }
      std::vector<double> row{t};
      for (double f : fractions) {
        const double xj = f * nn;
        const int j = std::min(int(xj), nn - 1);
        const double w = xj - j;
        const double right = j + 1 < nn ? p[j + 1] : 0.0;
        row.push_back((1 - w) * p[j] + w * right);
      }
      out.push_back(row);
    }
    return out;
  }
};

}  // namespace

TEST_CASE("Mandel: roots of tan(alpha) = C alpha lie in their intervals and satisfy the equation",
          "[verification][mandel]") {
  const Mandel m(1.0, 0.2, 0.5, 1.0, 1.0, 200);
  const double c = m.root_ratio();
  CHECK(c == Approx(0.8 / 0.3).epsilon(1e-14));
  const auto r = m.roots();
  REQUIRE(r.size() == 200);
  const double pi = 3.141592653589793;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double lo = i == 0 ? 0.0 : double(i) * pi;
    CHECK(r[i] > lo);
    CHECK(r[i] < lo + 0.5 * pi);
    CHECK(std::sin(r[i]) - c * r[i] * std::cos(r[i]) == Approx(0.0).margin(1e-12 * r[i]));
  }
}

TEST_CASE("Mandel: material constants, and the two forms of the consolidation coefficient agree",
          "[verification][mandel]") {
  const Mandel m = Mandel::from_materials(10.0, kLambda, kShear, kFluid, kPorosity, kConductivity, kWaterUnitWeight);
  const double k = kLambda + 2 * kShear / 3, mb = kFluid / kPorosity, ku = k + mb;
  CHECK(m.skempton() == Approx(mb / ku).epsilon(1e-13));
  CHECK(m.drained_poisson() == Approx(kLambda / (2 * (kLambda + kShear))).epsilon(1e-13));
  CHECK(m.undrained_poisson() == Approx((3 * ku - 2 * kShear) / (2 * (3 * ku + kShear))).epsilon(1e-13));
  const double b = m.skempton(), nu = m.drained_poisson(), nuu = m.undrained_poisson();
  const double kappa = kConductivity / kWaterUnitWeight;
  const double cheng = 2 * kappa * b * b * kShear * (1 - nu) * (1 + nuu) * (1 + nuu) / (9 * (1 - nuu) * (nuu - nu));
  CHECK(m.consolidation_coefficient() == Approx(cheng).epsilon(1e-12));
  // Incompressible water: B = 1, ν_u = 1/2, c = κ(K + 4G/3).
  const Mandel inc =
      Mandel::from_materials(10.0, kLambda, kShear, INFINITY, kPorosity, kConductivity, kWaterUnitWeight);
  CHECK(inc.skempton() == 1.0);
  CHECK(inc.undrained_poisson() == Approx(0.5).epsilon(1e-15));
  CHECK(inc.consolidation_coefficient() == Approx(kappa * (k + 4 * kShear / 3)).epsilon(1e-13));
}

TEST_CASE("Mandel: limits — undrained start, drained side, decay to zero", "[verification][mandel]") {
  const Mandel m = Mandel::from_materials(10.0, kLambda, kShear, kFluid, kPorosity, kConductivity, kWaterUnitWeight);
  const double p0 = m.initial_ratio();
  // The undrained value from the field equations (the finite-difference model's ζ = 0 state).
  const MandelFd fd{10.0, kLambda, kShear, kFluid, kPorosity, kConductivity / kWaterUnitWeight};
  CHECK(p0 == Approx(fd.undrained()).epsilon(1e-12));
  CHECK(m.p_step(0.0, 0.0) == p0);
  // Just after loading the whole strip is near p0 but for a boundary layer at the side; the
  // centre has risen by O(√(ct/a²)) only.
  const double t_small = 1e-7 * 100 / m.consolidation_coefficient();
  CHECK(m.p_step(0.0, t_small) / p0 == Approx(1.0).margin(2e-3));
  CHECK(m.p_step(5.0, t_small) / p0 == Approx(1.0).margin(2e-3));
  for (double t : {0.01, 0.5, 3.0}) CHECK(m.p_step(10.0, t) == 0.0);
  CHECK(std::abs(m.p_step(0.0, 10 * 100 / m.consolidation_coefficient())) < 1e-6 * p0);
  CHECK_THROWS_AS(m.p_step(10.5, 1.0), std::invalid_argument);
}

TEST_CASE("Mandel: the Mandel-Cryer overshoot for nu = 0.2 and incompressible constituents, and monotonic late decay",
          "[verification][mandel]") {
  // ν_u = 1/2, B = 1 (incompressible constituents): physics.md §4 quotes a peak of ≈ 1.107 p₀
  // at c t/a² ≈ 0.07.
  const Mandel m(1.0, 0.2, 0.5, 1.0, 1.0);
  const auto pk = m.peak();
  CHECK(pk.ratio == Approx(1.107).margin(0.001));
  CHECK(m.time_factor(pk.time) == Approx(0.07).margin(0.005));
  // After the peak the centre decays monotonically, and once one mode is left at the rate α₁².
  double last = pk.ratio * m.initial_ratio();
  for (double tf = m.time_factor(pk.time) * 1.05; tf < 3.0; tf *= 1.1) {
    const double v = m.p_step(0.0, tf);
    CHECK(v < last);
    last = v;
  }
  const double a1 = m.roots()[0];
  CHECK(m.p_step(0.0, 2.0) / m.p_step(0.0, 1.5) == Approx(std::exp(-a1 * a1 * 0.5)).epsilon(1e-6));
  // Before the peak it rises: the effect exists at all.
  CHECK(m.p_step(0.0, 0.02) > m.initial_ratio());
}

TEST_CASE("Mandel: the series matches an independent finite-difference solution (paper materials)",
          "[verification][mandel]") {
  const double a = 10.0;
  const Mandel m = Mandel::from_materials(a, kLambda, kShear, kFluid, kPorosity, kConductivity, kWaterUnitWeight);
  const double p0 = m.initial_ratio();
  const MandelFd fd{a, kLambda, kShear, kFluid, kPorosity, kConductivity / kWaterUnitWeight};
  const std::vector<double> times = {0.1, 0.3, 0.5, 1.0, 2.0, 4.0, 8.0};
  const std::vector<double> fractions = {0.0, 0.5, 0.9};
  const double dt = 2e-4;  // c dt/a² = 2.6e-5
  const auto num = fd.run(times, fractions, dt);
  double worst = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    for (std::size_t j = 0; j < fractions.size(); ++j) {
      const double series = m.p_step(fractions[j] * a, num[k][0]);
      worst = std::max(worst, std::abs(series - num[k][j + 1]) / p0);
    }
  }
  UNSCOPED_INFO("worst |series - FD| / p0 = " << worst);
  CHECK(worst < 3e-3);
  // The peak from the finite differences, sampled finely around the series' peak.
  const auto pk = m.peak();
  const auto near = fd.run({0.9 * pk.time, pk.time, 1.1 * pk.time}, {0.0}, dt);
  CHECK(near[1][1] > near[0][1]);
  CHECK(near[1][1] > near[2][1]);
  CHECK(near[1][1] / p0 == Approx(pk.ratio).margin(3e-3));
}

TEST_CASE("Mandel: Duhamel superposition reproduces the step response and is linear", "[verification][mandel]") {
  const Mandel m = Mandel::from_materials(10.0, kLambda, kShear, kFluid, kPorosity, kConductivity, kWaterUnitWeight);
  const std::vector<double> x = {0.0, 5.0, 10.0};
  // A step of 15 kPa at t = 0.2 s.
  const LoadHistory step = LoadHistory::step(15e3, 0.2);
  for (double t : {0.1, 0.2, 0.7, 3.0}) {
    const auto p = m.p_profile(step, x, t);
    for (std::size_t j = 0; j < x.size(); ++j)
      CHECK(p[j] == Approx(15e3 * m.p_step(x[j], t - 0.2)).margin(1e-9 * 15e3));
  }
  // A ramp over 0.5 s is the average of steps spread over it (midpoint rule on 2000 steps).
  const LoadHistory ramp = LoadHistory::ramp(15e3, 0.5);
  const double t = 1.2;
  const auto pr = m.p_profile(ramp, x, t);
  for (std::size_t j = 0; j < 2; ++j) {
    double avg = 0;
    const int nstep = 2000;
    for (int k = 0; k < nstep; ++k) avg += m.p_step(x[j], t - 0.5 * (k + 0.5) / nstep);
    CHECK(pr[j] == Approx(15e3 * avg / nstep).epsilon(1e-6));
  }
}

TEST_CASE("Mandel: the incremental Duhamel sum agrees with the batch one", "[verification][mandel]") {
  const Mandel m = Mandel::from_materials(5.0, kLambda, kShear, kFluid, kPorosity, 2e-3, kWaterUnitWeight);
  // A servo-like history: a smooth ramp over 0.3 s with a small oscillation, sampled every 1 ms.
  const double dt = 1e-3;
  sphmix::verification::MandelDuhamel inc(m, 0.0, 0.0, dt);
  LoadHistory batch;
  batch.add(0.0, 0.0);
  const std::vector<double> x = {0.0, 2.5, 4.9};
  for (int k = 1; k <= 1500; ++k) {
    const double t = k * dt;
    const double ramp = t < 0.3 ? 0.5 * (1 - std::cos(3.141592653589793 * t / 0.3)) : 1.0;
    const double sigma = 15e3 * ramp * (1 + 0.01 * std::sin(40 * t));
    inc.add(t, sigma);
    batch.add(t, sigma);
    if (k % 500 == 0) {
      const auto p = m.p_profile(batch, x, t);
      for (std::size_t j = 0; j < x.size(); ++j) CHECK(inc.p(x[j]) == Approx(p[j]).margin(1e-6 * 15e3));
    }
  }
}
