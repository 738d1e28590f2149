// 1-D consolidation reference (verification/biot1d.hpp). Every check compares the header's
// Fourier-series solution with a method that shares none of its code: the image (erfc) series
// for step loads, direct quadrature of the step response for ramps, and a Crank–Nicolson
// finite-difference solution of S ∂p/∂t = (k/γ_w) ∂²p/∂z² + (1/M) dσ/dt for general histories.
// The only pasted numbers are physics.md's sanity values (7.73 kPa, 8.45 kPa, 12.8 m²/s).
#include <sphmix/verification/biot1d.hpp>

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

using sphmix::verification::Biot1D;
using sphmix::verification::LoadHistory;

namespace {

// The paper's column (physics.md §2): H = 10 m, λ = 5583 kPa, μ = 8375 kPa, k = 0.01 m/s,
// ρ̃_f = 1000 kg/m³, g = 9.81 m/s², n = 0.33, 15 kPa load.
constexpr double kH = 10.0;
constexpr double kM = 5583e3 + 2.0 * 8375e3;
constexpr double kK = 0.01;
constexpr double kGammaW = 1000.0 * 9.81;
constexpr double kN = 0.33;
constexpr double kLoad = 15e3;
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kKfPaper = 1000.0 * 97.5 * 97.5;  // K_f = ρ̃ c_f² with c_f = 97.5 m/s

Biot1D terzaghi() { return {kH, kM, kInf, kN, kK, kGammaW}; }
Biot1D compressible() { return {kH, kM, kKfPaper, kN, kK, kGammaW}; }

/// Short-time (image) solution for a unit step load: 1 − p/(B) is the response to a unit
/// boundary value at the drained top, built from erfc sources reflected at z = 0 (odd, Dirichlet)
/// and z = H (even, Neumann). Converges fast for small c t/H², the opposite of the Fourier series.
double p_images(double b, double cv, double h, double z, double t) {
  if (t <= 0.0) return z > 0.0 ? b : 0.0;
  const double w = 2.0 * std::sqrt(cv * t);
  double u = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double a = std::erfc((2.0 * k * h + z) / w) + std::erfc((2.0 * (k + 1) * h - z) / w);
    u += (k % 2 == 0 ? 1.0 : -1.0) * a;
    if (a < 1e-300) break;
  }
  return b * (1.0 - u);
}

/// Crank–Nicolson finite differences for S ∂p/∂t = κ ∂²p/∂z² + (1/M) dσ/dt on nodes
/// z_i = i Δz (i = 0 … N), p_0 = 0, mirror node for ∂p/∂z = 0 at z = H. The load enters only
/// through its increments, so a piecewise-linear σ is integrated exactly in each step.
class FdColumn {
 public:
  FdColumn(int cells, double h, double storage, double kappa, double modulus)
      : n_(cells),
        dz_(h / cells),
        s_(storage),
        kappa_(kappa),
        m_(modulus),
        p_(static_cast<std::size_t>(cells) + 1, 0.0) {}

  void step(double dt, double new_sigma) {
    const double d = kappa_ * dt / (s_ * dz_ * dz_);
    const double src = (new_sigma - sigma_) / (m_ * s_);
    sigma_ = new_sigma;
    const auto n = static_cast<std::size_t>(n_);
    // Unknowns 1 … N; row i: −d/2 p_{i−1} + (1 + d) p_i − d/2 p_{i+1} (mirror: p_{N+1} = p_{N−1}).
    std::vector<double> rhs(n + 1), lower(n + 1), diag(n + 1), upper(n + 1);
    for (std::size_t i = 1; i <= n; ++i) {
      const double left = p_[i - 1];
      const double right = i < n ? p_[i + 1] : p_[n - 1];
      rhs[i] = p_[i] + 0.5 * d * (left - 2.0 * p_[i] + right) + src;
      lower[i] = i == n ? -d : -0.5 * d;
      diag[i] = 1.0 + d;
      upper[i] = -0.5 * d;
    }
    // Thomas algorithm; p_0 = 0 drops out of row 1.
    for (std::size_t i = 2; i <= n; ++i) {
      const double f = lower[i] / diag[i - 1];
      diag[i] -= f * upper[i - 1];
      rhs[i] -= f * rhs[i - 1];
    }
    p_[n] = rhs[n] / diag[n];
    for (std::size_t i = n - 1; i >= 1; --i) p_[i] = (rhs[i] - upper[i] * p_[i + 1]) / diag[i];
    p_[0] = 0.0;
  }

  /// p at depth z by linear interpolation between nodes.
  [[nodiscard]] double p(double z) const {
    const double x = z / dz_;
    const auto i = std::min(static_cast<std::size_t>(x), static_cast<std::size_t>(n_ - 1));
    const double f = x - static_cast<double>(i);
    return (1.0 - f) * p_[i] + f * p_[i + 1];
  }
  /// Settlement ∫ (σ − p)/M dz (trapezoid): the oedometric strain of the skeleton.
  [[nodiscard]] double settlement() const {
    double s = 0.0;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      const double w = (i == 0 || i + 1 == p_.size()) ? 0.5 : 1.0;
      s += w * (sigma_ - p_[i]) / m_;
    }
    return s * dz_;
  }

 private:
  int n_;
  double dz_, s_, kappa_, m_;
  std::vector<double> p_;
  double sigma_ = 0.0;
};

/// Composite Simpson rule of f over [a, b] with `intervals` (even) sub-intervals.
template <class F>
double simpson(F f, double a, double b, int intervals) {
  const double h = (b - a) / intervals;
  double s = f(a) + f(b);
  for (int i = 1; i < intervals; ++i) s += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

/// ∫ f(u) du over ages u ∈ [a, b] as ∫ f(w²) 2w dw, w = √u: the step responses behave like
/// erf(z/2√(c u)) and √u near u = 0, which the substitution makes smooth for Simpson's rule.
template <class F>
double age_integral(F f, double a, double b) {
  return simpson([&](double w) { return f(w * w) * 2.0 * w; }, std::sqrt(a), std::sqrt(b), 4000);
}

/// Deterministic noise in [−1, 1] (a 64-bit LCG), so the servo-like history is reproducible.
class Noise {
 public:
  double operator()() {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state_ >> 11) / static_cast<double>(1ULL << 52) - 1.0;
  }

 private:
  std::uint64_t state_ = 42;
};

}  // namespace

TEST_CASE("Terzaghi step load: Fourier series vs image series and physics.md 7.73 kPa", "[verification][biot1d]") {
  const Biot1D b = terzaghi();
  CHECK(b.loading_efficiency() == 1.0);
  CHECK(b.initial_settlement() == 0.0);
  CHECK(b.consolidation_coefficient() == Approx(kK * kM / kGammaW).epsilon(1e-14));
  // physics.md: c_v = kM/γ_w = 22.8 m²/s.
  CHECK(b.consolidation_coefficient() == Approx(22.8).epsilon(0.005));

  const double cv = kK * kM / kGammaW;
  const double p = kLoad * b.p_step(5.0, 1.0);
  const double p_ref = kLoad * p_images(1.0, cv, kH, 5.0, 1.0);
  CAPTURE(p, p_ref);
  CHECK(std::abs(p - p_ref) <= 1e-10 * kLoad);
  CHECK(p == Approx(7.73e3).epsilon(0.005));  // physics.md sanity value

  // Whole profile over T from 1e-6 to 1 (t from 4 µs to 4.4 s): the two series agree to round-off.
  for (const double t : {4e-6, 1e-4, 1e-3, 0.01, 0.1, 0.5, 1.0, 2.0, 4.4}) {
    for (int i = 0; i <= 20; ++i) {
      const double z = kH * i / 20.0;
      CAPTURE(t, z);
      CHECK(std::abs(b.p_step(z, t) - p_images(1.0, cv, kH, z, t)) <= 1e-12);
    }
  }
}

TEST_CASE("p_step at and near t = 0, and below the term cap", "[verification][biot1d]") {
  const Biot1D b = terzaghi();
  CHECK(b.p_step(0.0, 0.0) == 0.0);
  CHECK(b.p_step(1e-9, 0.0) == 1.0);
  CHECK(b.p_step(kH, 0.0) == 1.0);
  CHECK(b.p_step(5.0, -1.0) == 0.0);  // not loaded yet
  CHECK(b.terms_for(0.0) == b.max_terms());
  // terms_for(T) is the smallest N whose first omitted term has M_N² T ≥ ln 1e16.
  const double cutoff = std::log(1e16);
  for (const double tf : {1e-9, 1e-6, 1e-3, 0.1, 1.0}) {
    const std::size_t n = b.terms_for(tf);
    const double m_n = std::numbers::pi * (2.0 * static_cast<double>(n) + 1.0) / 2.0;
    const double m_prev = std::numbers::pi * (2.0 * static_cast<double>(n) - 1.0) / 2.0;
    CAPTURE(tf, n);
    CHECK(m_n * m_n * tf >= cutoff);
    CHECK((n == 1 || m_prev * m_prev * tf < cutoff));
  }

  // Below T_min = 3.73/N² the series is truncated at N terms, and the class comment promises
  // |error| ≤ 4B/(π(2N+1) sin(πz/2H)). A small cap (T_min ≈ 2.2e-7) keeps this test fast; the
  // default cap is checked at one depth.
  const double cv = b.consolidation_coefficient();
  {
    const double t = 1e-12 * kH * kH / cv;
    const auto n = static_cast<double>(b.max_terms());
    const double bound = 4.0 / (std::numbers::pi * (2.0 * n + 1.0) * std::sin(std::numbers::pi / 4.0));
    CHECK(std::abs(b.p_step(5.0, t) - 1.0) <= bound);
  }
  Biot1D capped = b;
  capped.set_max_terms(4096);
  const auto n = static_cast<double>(capped.max_terms());
  for (const double tf : {1e-8, 1e-10}) {
    const double t = tf * kH * kH / cv;
    for (int i = 1; i <= 200; ++i) {
      const double z = kH * i / 200.0;
      const double bound = 4.0 / (std::numbers::pi * (2.0 * n + 1.0) * std::sin(std::numbers::pi * z / (2.0 * kH)));
      const double err = std::abs(capped.p_step(z, t) - p_images(1.0, cv, kH, z, t));
      CAPTURE(tf, z, err, bound);
      CHECK(err <= bound);
    }
    CHECK(std::abs(capped.degree_of_consolidation(t) - 2.0 * std::sqrt(tf / std::numbers::pi)) <=
          2.0 / (std::numbers::pi * std::numbers::pi * n));
  }
  // At T just above T_min the series is complete again: round-off accuracy.
  const double t_ok = 1e-10 * kH * kH / cv;
  for (int i = 1; i <= 20; ++i) {
    const double z = kH * i / 20.0;
    CHECK(std::abs(b.p_step(z, t_ok) - p_images(1.0, cv, kH, z, t_ok)) <= 1e-12);
  }
}

TEST_CASE("compressible pore water (c_f = 97.5 m/s): storage, B, c_v as physics.md", "[verification][biot1d]") {
  const Biot1D b = compressible();
  const double s = kN / kKfPaper + 1.0 / kM;
  CHECK(b.storage() == Approx(s).epsilon(1e-14));
  CHECK(b.loading_efficiency() == Approx(1.0 / (kM * s)).epsilon(1e-14));
  CHECK(b.consolidation_coefficient() == Approx(kK / (kGammaW * s)).epsilon(1e-14));
  CHECK(kLoad * b.loading_efficiency() == Approx(8.45e3).epsilon(0.005));  // physics.md p₀
  CHECK(b.consolidation_coefficient() == Approx(12.8).epsilon(0.005));     // physics.md c_v
  CHECK(b.initial_settlement() == Approx(kH / (kM + kKfPaper / kN)).epsilon(1e-13));
  CHECK(b.final_settlement() == Approx(kH / kM).epsilon(1e-15));

  // Step response against the image series with the same B and c_v.
  for (const double t : {1e-3, 0.05, 0.3, 1.0, 3.0}) {
    for (int i = 0; i <= 20; ++i) {
      const double z = kH * i / 20.0;
      CAPTURE(t, z);
      CHECK(std::abs(b.p_step(z, t) - p_images(b.loading_efficiency(), b.consolidation_coefficient(), kH, z, t)) <=
            1e-12);
    }
  }
  // Undrained start: the whole column but the top at p₀ = Bσ.
  CHECK(b.p_step(kH, 1e-4) == Approx(b.loading_efficiency()).epsilon(1e-12));

  // A very stiff fluid recovers Terzaghi.
  const Biot1D stiff(kH, kM, 1e6 * kM, kN, kK, kGammaW);
  const Biot1D t = terzaghi();
  CHECK(stiff.p_step(5.0, 1.0) == Approx(t.p_step(5.0, 1.0)).epsilon(1e-5));
}

TEST_CASE("degree of consolidation and step settlement limits", "[verification][biot1d]") {
  for (const Biot1D& b : {terzaghi(), compressible()}) {
    const double cv = b.consolidation_coefficient();
    const double scale = kH * kH / cv;  // t for T = 1
    CHECK(b.degree_of_consolidation(0.0) == 0.0);
    CHECK(b.degree_of_consolidation(-1.0) == 0.0);
    CHECK(b.degree_of_consolidation(20.0 * scale) == Approx(1.0).epsilon(1e-15));
    CHECK(b.degree_of_consolidation(20.0 * scale) < 1.0 + 1e-15);
    // Short times: U = 2√(T/π) up to terms of order e^{−1/T} (semi-infinite column).
    for (const double tf : {1e-8, 1e-6, 1e-4, 0.01, 0.03}) {
      CAPTURE(tf);
      CHECK(b.degree_of_consolidation(tf * scale) == Approx(2.0 * std::sqrt(tf / std::numbers::pi)).epsilon(1e-9));
    }
    // U = 1 − p̄/B: average the step response over the depth by quadrature.
    for (const double tf : {0.02, 0.2, 0.8}) {
      const double t = tf * scale;
      const double mean = simpson([&](double z) { return b.p_step(z, t); }, 0.0, kH, 2000) / kH;
      CAPTURE(tf);
      CHECK(b.degree_of_consolidation(t) == Approx(1.0 - mean / b.loading_efficiency()).epsilon(1e-9));
    }
    // Monotone.
    double prev = 0.0;
    for (int i = 1; i <= 100; ++i) {
      const double u = b.degree_of_consolidation(0.02 * i * scale);
      CHECK(u > prev);
      prev = u;
    }
    // Settlement per unit load: s₀ at t = 0, s_∞ = H/M at the end.
    const double s0 = std::isinf(b.fluid_bulk_modulus()) ? 0.0 : kH / (kM + b.fluid_bulk_modulus() / kN);
    CHECK(b.settlement_step(0.0) == Approx(s0).margin(1e-20).epsilon(1e-13));
    CHECK(b.settlement_step(-1.0) == 0.0);
    CHECK(b.settlement_step(30.0 * scale) == Approx(kH / kM).epsilon(1e-14));
  }
}

TEST_CASE("boundary conditions: p = 0 at the drained top, dp/dz = 0 at the base", "[verification][biot1d]") {
  const LoadHistory ramp = LoadHistory::ramp(kLoad, 1.5);
  for (const Biot1D& b : {terzaghi(), compressible()}) {
    const double h = 1e-3;
    for (const double t : {0.05, 0.5, 1.0, 1.5, 3.0}) {
      CAPTURE(t);
      CHECK(b.p_step(0.0, t) == 0.0);
      CHECK(b.p(ramp, 0.0, t) == 0.0);
      // Second-order one-sided difference at z = H, against the scale B/H of a mid-depth gradient.
      auto dpdz_base = [&](auto f) { return (3.0 * f(kH) - 4.0 * f(kH - h) + f(kH - 2.0 * h)) / (2.0 * h); };
      const double g_step = dpdz_base([&](double z) { return b.p_step(z, t); });
      const double g_ramp = dpdz_base([&](double z) { return b.p(ramp, z, t) / kLoad; });
      const double mid = (b.p_step(5.0 + h, t) - b.p_step(5.0 - h, t)) / (2.0 * h);
      CAPTURE(g_step, g_ramp, mid);
      CHECK(std::abs(g_step) <= 1e-7 * b.loading_efficiency() / kH);
      CHECK(std::abs(g_ramp) <= 1e-7 * b.loading_efficiency() / kH);
      CHECK(std::abs(mid) > 1e-4 * b.loading_efficiency() / kH);  // the check above is not vacuous
    }
  }
}

TEST_CASE("Duhamel: steps and jumps reproduce the step response", "[verification][biot1d]") {
  const Biot1D b = compressible();
  const LoadHistory one = LoadHistory::step(kLoad);
  const LoadHistory late = LoadHistory::step(kLoad, 2.0);
  // 15 kPa at t = 0, unloaded to 9 kPa at t = 2 s (two samples at the same time).
  LoadHistory unload;
  unload.add(0.0, kLoad);
  unload.add(2.0, kLoad);
  unload.add(2.0, 9e3);
  CHECK(unload.stress(2.0) == 9e3);
  CHECK(unload.stress(1.0) == kLoad);
  CHECK(unload.stress(-1.0) == 0.0);

  for (const double t : {0.0, 1e-3, 0.3, 1.0, 2.0, 2.5, 6.0}) {
    for (int i = 0; i <= 10; ++i) {
      const double z = kH * i / 10.0;
      CAPTURE(t, z);
      CHECK(b.p(one, z, t) == Approx(kLoad * b.p_step(z, t)).margin(1e-9));
      CHECK(b.p(late, z, t) == Approx(kLoad * b.p_step(z, t - 2.0)).margin(1e-9));
      CHECK(b.p(unload, z, t) == Approx(kLoad * b.p_step(z, t) - (kLoad - 9e3) * b.p_step(z, t - 2.0)).margin(1e-9));
    }
    CHECK(b.settlement(one, t) == Approx(kLoad * b.settlement_step(t)).epsilon(1e-12));
    CHECK(b.settlement(late, t) == Approx(kLoad * b.settlement_step(t - 2.0)).margin(1e-15).epsilon(1e-12));
    CHECK(b.settlement(unload, t) ==
          Approx(kLoad * b.settlement_step(t) - (kLoad - 9e3) * b.settlement_step(t - 2.0)).epsilon(1e-12));
  }
  const LoadHistory none;
  CHECK(b.p(none, 5.0, 1.0) == 0.0);
  CHECK(b.settlement(none, 1.0) == 0.0);
}

TEST_CASE("Duhamel: linear ramp then constant vs quadrature of the step response", "[verification][biot1d]") {
  const double tr = 2.0;
  const LoadHistory ramp = LoadHistory::ramp(kLoad, tr);
  CHECK(ramp.stress(1.0) == Approx(kLoad / 2.0));
  for (const Biot1D& b : {terzaghi(), compressible()}) {
    const double rate = kLoad / tr;
    for (const double t : {0.1, 1.0, 2.0, 2.001, 2.5, 4.0, 8.0}) {
      const double end = std::min(t, tr);
      for (const double z : {0.25, 1.0, 5.0, 9.0, 10.0}) {
        const double ref = rate * age_integral([&](double u) { return b.p_step(z, u); }, t - end, t);
        CAPTURE(t, z, ref);
        CHECK(b.p(ramp, z, t) == Approx(ref).margin(1e-6 * kLoad));
      }
      const double s_ref = rate * age_integral([&](double u) { return b.settlement_step(u); }, t - end, t);
      CAPTURE(t);
      CHECK(b.settlement(ramp, t) == Approx(s_ref).epsilon(1e-7));
    }
    // Continuity across a sample: just before, at and just after the end of the ramp.
    CHECK(b.p(ramp, 5.0, tr - 1e-9) == Approx(b.p(ramp, 5.0, tr)).margin(1e-4));
    CHECK(b.p(ramp, 5.0, tr + 1e-9) == Approx(b.p(ramp, 5.0, tr)).margin(1e-4));
    // Long after, everything drains and the settlement is σ H/M.
    CHECK(std::abs(b.p(ramp, kH, 200.0)) <= 1e-9);
    CHECK(b.settlement(ramp, 200.0) == Approx(kLoad * kH / kM).epsilon(1e-12));
  }
}

TEST_CASE("mean pressure and drained volume: quadrature, undrained start, Darcy flux at the top",
          "[verification][biot1d]") {
  const LoadHistory step = LoadHistory::step(kLoad);
  const LoadHistory ramp = LoadHistory::ramp(kLoad, 0.7);
  for (const Biot1D& b : {terzaghi(), compressible()}) {
    for (const LoadHistory* load : {&step, &ramp}) {
      // p̄ against composite Simpson quadrature of the profile (400 intervals).
      for (const double t : {0.05, 0.5, 2.0, 10.0}) {
        std::vector<double> z(401);
        for (std::size_t i = 0; i < z.size(); ++i) z[i] = kH * double(i) / 400.0;
        const std::vector<double> p = b.p_profile(*load, z, t);
        double simpson = p.front() + p.back();
        for (std::size_t i = 1; i + 1 < z.size(); ++i) simpson += (i % 2 ? 4.0 : 2.0) * p[i];
        simpson *= (kH / 400.0) / 3.0 / kH;
        CAPTURE(t);
        CHECK(b.mean_pressure(*load, t) == Approx(simpson).margin(1e-6 * kLoad));
      }
      // The rate of drained volume is the Darcy flux through the top, (k/γ_w) ∂p/∂z at z = 0
      // (one-sided second-order difference in z, central difference in t).
      for (const double t : {1.0, 3.0, 8.0}) {
        const double dz = 1e-3 * kH, dt = 1e-3;
        const double z3[3] = {0.0, dz, 2.0 * dz};
        const std::vector<double> p = b.p_profile(*load, z3, t);
        const double flux = kK / kGammaW * (-3.0 * p[0] + 4.0 * p[1] - p[2]) / (2.0 * dz);
        const double rate = (b.drained_volume(*load, t + dt) - b.drained_volume(*load, t - dt)) / (2.0 * dt);
        CAPTURE(t, flux, rate);
        CHECK(rate == Approx(flux).epsilon(1e-4));
      }
      // Long after, all the settlement volume has drained.
      CHECK(b.drained_volume(*load, 300.0) == Approx(kLoad * kH / kM).epsilon(1e-12));
    }
    // An undrained (sudden) load drains nothing: the pore volume it removes, s₀σ, is what the
    // compressed water gives up, n H B σ/K_f.
    CHECK(std::abs(b.drained_volume(step, 0.0)) <= 1e-15 * kLoad * kH / kM);
  }
  // For the paper's water the difference at 10 s is not small: the water still holds ≈ 1.5 %.
  const Biot1D b = compressible();
  const double stored = 1.0 - b.drained_volume(step, 10.0) / b.settlement(step, 10.0);
  CAPTURE(stored);
  CHECK(stored > 0.01);
  CHECK(stored < 0.02);
}

TEST_CASE("Duhamel vs finite differences for a servo-like noisy history; compression", "[verification][biot1d]") {
  // A plate stress that lags its 15 kPa target with a 0.3 s time constant plus ±50 Pa servo
  // noise, 20 000 samples over 5 s: the size of a measured record.
  const int samples = 20000;
  const double dt = 5.0 / samples;
  LoadHistory h;
  h.reserve(samples + 1);
  Noise noise;
  std::vector<double> sigma(samples + 1);
  for (int i = 0; i <= samples; ++i) {
    const double t = i * dt;
    sigma[static_cast<std::size_t>(i)] = i == 0 ? 0.0 : kLoad * (1.0 - std::exp(-t / 0.3)) + 50.0 * noise();
    h.add(t, sigma[static_cast<std::size_t>(i)]);
  }
  std::vector<double> depths;
  for (int i = 0; i <= 20; ++i) depths.push_back(kH * i / 20.0);
  const std::vector<int> out_steps = {400, 1000, 2000, 4000, 6000, 8000, 10000, 12000, 16000, 20000};

  for (const Biot1D& b : {terzaghi(), compressible()}) {
    // FD: 400 cells, 4 sub-steps per sample with the load interpolated linearly.
    FdColumn fd(400, kH, b.storage(), kK / kGammaW, kM);
    std::vector<std::vector<double>> p_fd, p_du;
    std::vector<double> s_fd, s_du;
    const auto start = std::chrono::steady_clock::now();
    for (const int n : out_steps) p_du.push_back(b.p_profile(h, depths, n * dt));
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WARN("Duhamel, 20001 samples, 21 depths x 10 times: " << elapsed << " s");
    std::size_t next = 0;
    for (int i = 1; i <= samples; ++i) {
      const double s_prev = sigma[static_cast<std::size_t>(i - 1)], s_now = sigma[static_cast<std::size_t>(i)];
      for (int sub = 1; sub <= 4; ++sub) fd.step(dt / 4.0, s_prev + (s_now - s_prev) * sub / 4.0);
      if (next < out_steps.size() && i == out_steps[next]) {
        std::vector<double> prof;
        prof.reserve(depths.size());
        for (const double z : depths) prof.push_back(fd.p(z));
        p_fd.push_back(prof);
        s_fd.push_back(fd.settlement());
        s_du.push_back(b.settlement(h, i * dt));
        ++next;
      }
    }
    REQUIRE(p_fd.size() == out_steps.size());
    for (std::size_t k = 0; k < out_steps.size(); ++k) {
      for (std::size_t i = 0; i < depths.size(); ++i) {
        CAPTURE(out_steps[k] * dt, depths[i]);
        CHECK(p_du[k][i] == Approx(p_fd[k][i]).margin(1e-5 * kLoad));
      }
      CHECK(s_du[k] == Approx(s_fd[k]).epsilon(1e-4));
    }

    // Compression: fewer samples, and the response moves by at most 2 B tol (p) and (H/M) tol
    // (settlement). 20 Pa is inside the ±50 Pa noise, 100 Pa smooths it away.
    for (const double tol : {20.0, 100.0}) {
      const LoadHistory c = h.compressed(tol);
      CAPTURE(tol, c.size());
      WARN("compressed(" << tol << " Pa): " << h.size() << " -> " << c.size() << " samples");
      CHECK(c.size() < (tol > 50.0 ? h.size() / 100 : h.size()));
      for (int i = 0; i <= samples; i += 7) {
        CHECK(std::abs(c.stress(i * dt) - h.stress(i * dt)) <= tol * (1.0 + 1e-12));
        CHECK(std::abs(c.stress((i + 0.5) * dt) - h.stress((i + 0.5) * dt)) <= tol * (1.0 + 1e-12));
      }
      for (std::size_t k = 0; k < out_steps.size(); ++k) {
        const double t = out_steps[k] * dt;
        const std::vector<double> pc = b.p_profile(c, depths, t);
        for (std::size_t i = 0; i < depths.size(); ++i) {
          CHECK(std::abs(pc[i] - p_du[k][i]) <= 2.0 * b.loading_efficiency() * tol);
        }
        CHECK(std::abs(b.settlement(c, t) - b.settlement(h, t)) <= kH / kM * tol);
      }
    }
  }
}

TEST_CASE("cached response (history rows of a run) equals the direct one, and depends on (load, t) only",
          "[verification][biot1d]") {
  // A run's record: the plate stress every 1 ms, lagging 15 kPa with servo noise, with an
  // unloading jump (two samples at one time) and a pause (a constant stretch) inside.
  const double dt = 1e-3;
  const int samples = 3000;
  LoadHistory h;
  Noise noise;
  h.add(0.0, 0.0);
  std::vector<double> rows;  // the times the cache is asked at, as the example asks
  for (int i = 1; i <= samples; ++i) {
    const double t = i * dt;
    double sigma = kLoad * (1.0 - std::exp(-t / 0.3)) + 50.0 * noise();
    if (i > 1800) sigma -= 4e3;
    if (i > 2200 && i < 2400) sigma = 11e3;
    if (i == 1801) h.add(t, h.samples().back().stress);  // the jump: the old value, then the new
    h.add(t, sigma);
    rows.push_back(t);
    if (i % 7 == 0) rows.push_back(t + 0.4 * dt);  // between samples: a piece clipped at t
  }
  rows.push_back(samples * dt + 0.25);  // after the last sample: σ constant
  // The two differ by rounding only: the direct sum adds each mode's terms one by one, so its
  // own rounding error is bounded by (terms − 1) ε Σ|term| (recursive summation), and the
  // cached one groups them by block, with smaller bounds. A term is at most |Δσ| of its event,
  // so n ε TV(σ) (n samples) bounds both; a lost, doubled or misdecayed event would be off by
  // about its |Δσ|, some 50 Pa here, eleven orders of magnitude more.
  double tv = 0.0;
  for (std::size_t k = 1; k < h.size(); ++k) tv += std::abs(h.samples()[k].stress - h.samples()[k - 1].stress);
  const double eps = std::numeric_limits<double>::epsilon();

  for (const Biot1D& b : {terzaghi(), compressible()}) {
    // p̄ = B Σ(…) and s = s_∞ σ − B (H/M) Σ(…), so Δs = (H/M) Δp̄; drained adds (n H/K_f) Δp̄.
    const double tol_p = static_cast<double>(h.size()) * eps * tv;
    const double tol_s = tol_p * kH / kM;
    const double tol_d = tol_p * (kH / kM + kN * kH / b.fluid_bulk_modulus());
    Biot1D::ResponseCache walked;
    for (const double t : rows) {
      // The history as the run knows it at t: samples up to t only.
      LoadHistory known;
      for (const auto& smp : h.samples())
        if (smp.time <= t) known.add(smp.time, smp.stress);
      const auto direct = b.response(known, t);
      const auto cached = b.response(known, t, walked);
      CAPTURE(t);
      CHECK(std::abs(cached.mean_pressure - direct.mean_pressure) <= tol_p);
      CHECK(std::abs(cached.settlement - direct.settlement) <= tol_s);
      CHECK(std::abs(cached.drained_volume - direct.drained_volume) <= tol_d);
    }
    // Blocks of 64 samples are complete once the sample ending them is past: (3002 − 1)/64.
    CHECK(walked.blocks() == (h.size() - 1) / Biot1D::ResponseCache::block_samples);
    // What a restarted run computes with a fresh cache is bit for bit what the walked one gives.
    for (const double t : {0.5, 1.8005, 2.3, 3.0}) {
      Biot1D::ResponseCache fresh;
      const auto a = b.response(h, t, fresh);
      const auto c = b.response(h, t, walked);
      CHECK(a.mean_pressure == c.mean_pressure);
      CHECK(a.settlement == c.settlement);
      CHECK(a.drained_volume == c.drained_volume);
      // Earlier times than the cache has seen, with later samples present: still the direct value.
      const auto d = b.response(h, t);
      CHECK(std::abs(c.mean_pressure - d.mean_pressure) <= tol_p);
    }
    // A different, shorter history through the same cache: dropped and rebuilt, not misread.
    const LoadHistory other = LoadHistory::ramp(kLoad, 0.5);
    const auto r = b.response(other, 1.0, walked);
    CHECK(walked.blocks() == 0);
    CHECK(std::abs(r.settlement - b.settlement(other, 1.0)) <= 2.0 * eps * kLoad * kH / kM);
  }
}

TEST_CASE("compression keeps jumps, ends and exact lines", "[verification][biot1d]") {
  LoadHistory h;
  for (int i = 0; i <= 100; ++i) h.add(0.01 * i, 1000.0 * i);  // one straight line
  h.add(1.0, 0.0);                                             // jump down
  for (int i = 1; i <= 100; ++i) h.add(1.0 + 0.01 * i, 0.0);   // constant
  const LoadHistory c = h.compressed(1e-9);
  REQUIRE(c.size() == 4);
  CHECK(c.samples()[0].time == 0.0);
  CHECK(c.samples()[1].time == 1.0);
  CHECK(c.samples()[1].stress == Approx(1e5));
  CHECK(c.samples()[2].time == 1.0);
  CHECK(c.samples()[2].stress == 0.0);
  CHECK(c.samples()[3].time == Approx(2.0));
  const Biot1D b = terzaghi();
  for (const double t : {0.5, 1.0, 1.3, 2.5}) {
    CHECK(b.p(c, 5.0, t) == Approx(b.p(h, 5.0, t)).margin(1e-6));
  }
}

TEST_CASE("invalid parameters are rejected", "[verification][biot1d]") {
  CHECK_THROWS_AS(Biot1D(0.0, kM, kInf, kN, kK, kGammaW), std::invalid_argument);
  CHECK_THROWS_AS(Biot1D(kH, -1.0, kInf, kN, kK, kGammaW), std::invalid_argument);
  CHECK_THROWS_AS(Biot1D(kH, kM, 0.0, kN, kK, kGammaW), std::invalid_argument);
  CHECK_THROWS_AS(Biot1D(kH, kM, kInf, 1.5, kK, kGammaW), std::invalid_argument);
  CHECK_THROWS_AS(Biot1D(kH, kM, kInf, kN, 0.0, kGammaW), std::invalid_argument);
  CHECK_THROWS_AS(Biot1D(kH, kM, kInf, kN, kK, std::nan("")), std::invalid_argument);
  const Biot1D b = terzaghi();
  CHECK_THROWS_WITH(b.p_step(10.5, 1.0), Catch::Contains("outside [0, H"));
  CHECK_THROWS_AS(b.p_step(-0.1, 1.0), std::invalid_argument);
  LoadHistory h;
  h.add(1.0, 5.0);
  CHECK_THROWS_WITH(h.add(0.5, 5.0), Catch::Contains("earlier"));
  CHECK_THROWS_AS(h.add(2.0, kInf), std::invalid_argument);
  CHECK_THROWS_AS(h.compressed(-1.0), std::invalid_argument);
}

TEST_CASE("cached response at low permeability: the short-time form equals the modal sums", "[verification][biot1d]") {
  // response(load, t, cache) sums the events younger than T_s H²/c_v in the short-time form
  // (1 − U(a) = 1 − 2√(c_v a/π)/H) and the older ones in modes; response(load, t) sums all of
  // them in modes. At k = 1e-6 m/s (c_v = 1.3e-3 m²/s, T_s H²/c_v = 1 560 s) every event of a
  // run is young; at k = 0.1 the split runs through the history, and a piece straddles it.
  // Both are exact to round-off. The direct sum's rounding grows with its number of modes N
  // (up to 10⁴ here), and it cancels the current piece's closed form r₀ H²/(3c_v) against its
  // modal part (10⁸–10⁹ Pa here at k = 1e-6 m/s): hence (samples + N) ε TV(σ) + 4ε max|r| H²/(3c_v).
  const double dt = 2e-3;
  LoadHistory h;
  Noise noise;
  h.add(0.0, 0.0);
  h.add(0.0, 0.5 * kLoad);  // a step at t = 0
  for (int i = 1; i <= 400; ++i) h.add(i * dt, kLoad * (1.0 - 0.5 * std::exp(-i * dt / 0.2)) + 50.0 * noise());
  double tv = 0.0, slope = 0.0;
  for (std::size_t k = 1; k < h.size(); ++k) {
    const auto &a = h.samples()[k - 1], &b = h.samples()[k];
    tv += std::abs(b.stress - a.stress);
    if (b.time > a.time) slope = std::max(slope, std::abs(b.stress - a.stress) / (b.time - a.time));
  }
  const double eps = std::numeric_limits<double>::epsilon();
  for (const double k : {1e-6, 1e-3, 0.1}) {
    const Biot1D b(kH, kM, kKfPaper, kN, k, kGammaW);
    Biot1D::ResponseCache cache;
    for (const double t : {0.001, 0.0105, 0.2, 0.5003, 0.8}) {
      LoadHistory known;
      for (const auto& smp : h.samples())
        if (smp.time <= t) known.add(smp.time, smp.stress);
      const auto direct = b.response(known, t);
      const auto cached = b.response(known, t, cache);
      const double n = double(known.size() + b.terms_for(b.time_factor(t)));
      const double tol = n * eps * tv + 4.0 * eps * slope * kH * kH / (3.0 * b.consolidation_coefficient());
      CAPTURE(k, t, b.short_time_factor * kH * kH / b.consolidation_coefficient());
      CHECK(std::abs(cached.mean_pressure - direct.mean_pressure) <= tol);
      CHECK(std::abs(cached.settlement - direct.settlement) <= tol * kH / kM);
    }
  }
  // The short-time form against a closed form: a step σ at t = 0 leaves p̄ = Bσ(1 − 2√(c_v t/π)/H).
  const Biot1D low(kH, kM, kKfPaper, kN, 1e-6, kGammaW);
  const LoadHistory step = LoadHistory::step(kLoad);
  Biot1D::ResponseCache cache;
  for (const double t : {0.01, 1.0, 100.0}) {
    const double root = std::sqrt(low.consolidation_coefficient() * t / std::numbers::pi);
    const double expected = low.loading_efficiency() * kLoad * (1.0 - 2.0 * root / kH);
    CHECK(low.response(step, t, cache).mean_pressure == Approx(expected).epsilon(1e-13));
  }
}
