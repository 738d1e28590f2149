#pragma once
/// \file
/// Mandel's problem (Mandel 1953; the series of Cheng & Detournay 1988 and Abousleiman et al.
/// 1996): a saturated poroelastic strip −a ≤ x ≤ a in plane strain, squeezed between rigid,
/// frictionless, impermeable plates that carry a constant total force 2F (per unit length, the
/// mean applied stress σ = F/a, compression positive), its sides x = ±a drained (p = 0) and
/// traction-free. The load is carried at first undrained, p₀ = B(1 + ν_u)σ/3 throughout; then
/// the sides drain, the softening edge sheds load onto the still undrained core, and the centre
/// pressure first *rises* above p₀ (the Mandel–Cryer effect) before it decays:
///
///   p(x, t) = 2 p₀ Σ_i  sin α_i / (α_i − sin α_i cos α_i) · (cos(α_i x/a) − cos α_i) · exp(−α_i² c t/a²),
///
/// with α_i the positive roots of tan α = C α, C = (1 − ν)/(ν_u − ν) (> 1, so α₁ ∈ (0, π/2) and
/// α_i ∈ ((i − 1)π, (i − 1)π + π/2)), ν and ν_u the drained and undrained Poisson ratios, B
/// Skempton's coefficient and c the consolidation coefficient.
///
/// Material constants for sphmix's mixture (incompressible grains, Biot coefficient α = 1): the
/// skeleton's drained bulk modulus K = λ + 2G/3 and shear modulus G, the Biot modulus
/// M_b = K_f/n, K_u = K + M_b, B = M_b/K_u, ν = (3K − 2G)/(2(3K + G)), ν_u the same with K_u, and
/// c = κ M_b (K + 4G/3)/(K_u + 4G/3), κ = k/γ_w (Darcy: q = −κ∇p). (Cheng & Detournay's form
/// c = 2κB²G(1 − ν)(1 + ν_u)²/(9(1 − ν_u)(ν_u − ν)) is the same number; the unit test checks.)
/// For a history σ(t) the response is superposed (Duhamel), with the LoadHistory convention of
/// load_history.hpp (piecewise linear, jumps allowed).

#include <sphmix/verification/biot1d.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

namespace sphmix::verification {

/// The peak of the centre pressure under a step load.
struct MandelPeak {
  double time;   ///< [s]
  double ratio;  ///< p(0, t_peak)/p₀
};

class Mandel {
 public:
  /// From the dimensionless constants: half-width a [m], drained and undrained Poisson ratios
  /// (−1 < ν < ν_u ≤ 1/2), Skempton's B ∈ (0, 1], consolidation coefficient c [m²/s].
  /// `max_roots` roots of tan α = Cα are computed once.
  Mandel(double half_width, double nu, double nu_u, double skempton, double consolidation, std::size_t max_roots = 4000)
      : a_(half_width), nu_(nu), nu_u_(nu_u), b_(skempton), c_(consolidation) {
    using detail::number;
    using detail::require;
    require(half_width > 0 && std::isfinite(half_width), "Mandel: half-width a must be > 0, got " + number(half_width));
    require(nu > -1 && nu < nu_u && nu_u <= 0.5,
            "Mandel: need -1 < nu < nu_u <= 0.5, got nu = " + number(nu) + ", nu_u = " + number(nu_u));
    require(skempton > 0 && skempton <= 1, "Mandel: Skempton's B must be in (0, 1], got " + number(skempton));
    require(consolidation > 0 && std::isfinite(consolidation),
            "Mandel: consolidation coefficient c must be > 0, got " + number(consolidation));
    require(max_roots >= 1, "Mandel: need at least one root");
    ratio_ = (1 - nu) / (nu_u - nu);
    roots_.reserve(max_roots);
    for (std::size_t i = 1; i <= max_roots; ++i) roots_.push_back(find_root(i));
    coeff_.reserve(max_roots);
    for (double al : roots_) coeff_.push_back(std::sin(al) / (al - std::sin(al) * std::cos(al)));
  }

  /// From sphmix's material constants (incompressible grains): drained Lamé λ and shear
  /// modulus G of the skeleton [Pa], water bulk modulus K_f [Pa] (+∞: incompressible water),
  /// porosity n, hydraulic conductivity k [m/s], unit weight of water γ_w [N/m³].
  [[nodiscard]] static Mandel from_materials(double half_width, double lambda, double shear_modulus,
                                             double fluid_bulk_modulus, double porosity, double conductivity,
                                             double unit_weight_water, std::size_t max_roots = 4000) {
    using detail::number;
    using detail::require;
    require(shear_modulus > 0, "Mandel: shear modulus must be > 0, got " + number(shear_modulus));
    require(fluid_bulk_modulus > 0, "Mandel: K_f must be > 0, got " + number(fluid_bulk_modulus));
    require(porosity > 0 && porosity <= 1, "Mandel: porosity must be in (0, 1], got " + number(porosity));
    require(conductivity > 0 && unit_weight_water > 0, "Mandel: k and gamma_w must be > 0");
    const double g = shear_modulus;
    const double k = lambda + 2 * g / 3;
    require(k > 0, "Mandel: the drained bulk modulus lambda + 2G/3 must be > 0, got " + number(k));
    // Ratios in 1/M_b = n/K_f, so that K_f = ∞ gives B = 1, ν_u = 1/2, c = κ(K + 4G/3).
    const double inv_mb = porosity / fluid_bulk_modulus;
    const double nu = (3 * k - 2 * g) / (2 * (3 * k + g));
    const double skempton = 1 / (1 + k * inv_mb);  // M_b/(K + M_b)
    const double ku_mb = 1 + k * inv_mb;           // K_u/M_b, K_u = K + M_b
    const double nu_u = (3 * ku_mb - 2 * g * inv_mb) / (2 * (3 * ku_mb + g * inv_mb));
    const double md = k + 4 * g / 3;
    const double kappa = conductivity / unit_weight_water;
    const double consolidation = kappa * md / (1 + md * inv_mb);  // κ M_b M_d/(M_b + M_d)
    return Mandel(half_width, nu, nu_u, skempton, consolidation, max_roots);
  }

  [[nodiscard]] double half_width() const { return a_; }
  [[nodiscard]] double drained_poisson() const { return nu_; }
  [[nodiscard]] double undrained_poisson() const { return nu_u_; }
  [[nodiscard]] double skempton() const { return b_; }
  [[nodiscard]] double consolidation_coefficient() const { return c_; }
  /// C = (1 − ν)/(ν_u − ν) of tan α = C α.
  [[nodiscard]] double root_ratio() const { return ratio_; }
  [[nodiscard]] std::span<const double> roots() const { return roots_; }
  /// p₀/σ = B(1 + ν_u)/3: the undrained pressure per unit mean applied stress.
  [[nodiscard]] double initial_ratio() const { return b_ * (1 + nu_u_) / 3; }
  /// Dimensionless time c t/a².
  [[nodiscard]] double time_factor(double t) const { return c_ * t / (a_ * a_); }

  /// Roots needed for a lag `t`: the first dropped mode is below 1e-16 of its coefficient
  /// (α² c t/a² ≥ ln 1e16), capped at the computed roots.
  [[nodiscard]] std::size_t terms_for(double t) const {
    if (!(t > 0)) return roots_.size();
    const double alpha_max = std::sqrt(detail::series_cutoff / time_factor(t));
    const double n = std::ceil(alpha_max / std::numbers::pi) + 1;
    return n >= double(roots_.size()) ? roots_.size() : std::size_t(n);
  }

  /// Pore pressure at x (|x| ≤ a, from the centre) at time t after a unit step of σ at t = 0
  /// [Pa per Pa]. t ≤ 0 gives the undrained value p₀/σ inside and 0 on the drained side.
  [[nodiscard]] double p_step(double x, double t) const {
    check_x(x);
    if (std::abs(x) >= a_) return 0.0;
    if (!(t > 0)) return t < 0 ? 0.0 : initial_ratio();
    const std::size_t n = terms_for(t);
    const double tf = time_factor(t);
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += mode(i, x) * std::exp(-roots_[i] * roots_[i] * tf);
    return 2 * initial_ratio() * sum;
  }

  /// Pore pressure [Pa] at the points `x` at time t under the load history σ(t) (mean applied
  /// stress, compression positive), by Duhamel superposition: every jump Δσ at t₀ adds
  /// Δσ p_step(x, t − t₀) (exact at t₀ = t, where the series converges only conditionally), and
  /// every linear piece of slope σ′ on [t₀, t₁] adds, mode by mode,
  /// 2p₀/σ A_i(x) σ′ ∫_{t₀}^{t₁} exp(−λ_i (t − τ)) dτ, λ_i = α_i² c/a² (a series in 1/α³). The
  /// cost is (pieces × roots): compress a long measured history first (LoadHistory::compressed).
  [[nodiscard]] std::vector<double> p_profile(const LoadHistory& load, std::span<const double> x, double t) const {
    for (double xi : x) check_x(xi);
    std::vector<double> out(x.size(), 0.0);
    const auto s = load.samples();
    if (s.empty() || !(t >= s.front().time)) return out;
    auto add_jump = [&](double t0, double ds) {
      for (std::size_t j = 0; j < x.size(); ++j) out[j] += ds * p_step(x[j], t - t0);
    };
    add_jump(s.front().time, s.front().stress);
    // Linear pieces up to t; the modes needed are those of the piece that ends last.
    double min_lag = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < s.size() && s[k].time < t; ++k) {
      if (s[k + 1].time > s[k].time) min_lag = std::min(min_lag, t - std::min(s[k + 1].time, t));
    }
    const std::size_t n = std::isinf(min_lag) ? 0 : terms_for(min_lag);
    const double rate = c_ / (a_ * a_);
    std::vector<double> integral(n, 0.0);
    for (std::size_t k = 0; k + 1 < s.size() && s[k].time <= t; ++k) {
      const double t0 = s[k].time, t1 = s[k + 1].time;
      const double ds = s[k + 1].stress - s[k].stress;
      if (t1 == t0) {
        add_jump(t0, ds);
        continue;
      }
      if (t0 >= t) continue;
      const double slope = ds / (t1 - t0);
      const double end = std::min(t1, t);
      for (std::size_t i = 0; i < n; ++i) {
        const double lam = roots_[i] * roots_[i] * rate;
        // ∫_{t0}^{end} e^{−λ(t−τ)} dτ = e^{−λ(t−end)} (1 − e^{−λ(end−t0)})/λ
        integral[i] += slope * std::exp(-lam * (t - end)) * -std::expm1(-lam * (end - t0)) / lam;
      }
    }
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (std::abs(x[j]) >= a_) continue;
      double sum = 0;
      for (std::size_t i = 0; i < n; ++i) sum += mode(i, x[j]) * integral[i];
      out[j] += 2 * initial_ratio() * sum;
    }
    return out;
  }

  /// The maximum over t of the step response at x (the centre by default), located on a
  /// logarithmic grid of c t/a² ∈ [1e-4, 2] and refined by golden-section search.
  [[nodiscard]] MandelPeak peak(double x = 0.0) const {
    const double scale = a_ * a_ / c_;
    double best_tf = 1e-4, best = -1;
    for (int k = 0; k <= 400; ++k) {
      const double tf = 1e-4 * std::pow(2e4, k / 400.0);
      const double v = p_step(x, tf * scale);
      if (v > best) {
        best = v;
        best_tf = tf;
      }
    }
    double lo = best_tf / std::pow(2e4, 1 / 400.0), hi = best_tf * std::pow(2e4, 1 / 400.0);
    const double phi = (std::sqrt(5.0) - 1) / 2;
    for (int it = 0; it < 80; ++it) {
      const double m1 = hi - phi * (hi - lo), m2 = lo + phi * (hi - lo);
      if (p_step(x, m1 * scale) > p_step(x, m2 * scale)) {
        hi = m2;
      } else {
        lo = m1;
      }
    }
    const double t = 0.5 * (lo + hi) * scale;
    return {t, p_step(x, t) / initial_ratio()};
  }

 private:
  void check_x(double x) const {
    detail::require(std::isfinite(x) && std::abs(x) <= a_ * (1 + 1e-12),
                    "Mandel: x = " + detail::number(x) + " is outside the strip |x| <= a = " + detail::number(a_));
  }
  // Coefficient of mode i at x: sin α/(α − sin α cos α) (cos(α x/a) − cos α).
  [[nodiscard]] double mode(std::size_t i, double x) const {
    const double al = roots_[i];
    return coeff_[i] * (std::cos(al * x / a_) - std::cos(al));
  }
  // i-th positive root (1-based) of f(α) = sin α − C α cos α, which changes sign once on its
  // interval: (0, π/2) for i = 1 (f ≈ (1 − C)α < 0 near 0, f(π/2) = 1), ((i − 1)π, (i − 1)π + π/2)
  // after. Bisection to the last bit (robust; the roots are computed once).
  [[nodiscard]] double find_root(std::size_t i) const {
    const double pi = std::numbers::pi;
    double lo = i == 1 ? 1e-12 : double(i - 1) * pi, hi = double(i - 1) * pi + 0.5 * pi;
    auto f = [this](double al) { return std::sin(al) - ratio_ * al * std::cos(al); };
    double flo = f(lo);
    for (int it = 0; it < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double fm = f(mid);
      if ((fm < 0) == (flo < 0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    return 0.5 * (lo + hi);
  }

  double a_, nu_, nu_u_, b_, c_;
  double ratio_ = 0;
  std::vector<double> roots_, coeff_;
};

/// Duhamel superposition of Mandel's series, updated as a load history is recorded: O(modes)
/// per new sample instead of O(samples × modes) per evaluation (Mandel::p_profile), for a
/// measured plate stress recorded every step. The history starts with a jump σ₀ at t₀ (its
/// response in closed form, p_step), then is linear between the samples added. The modes kept
/// are those a lag of `shortest_lag` needs (the step between samples): a linear piece's mode
/// sum converges as 1/α³, so the truncation is below 1e-16 of each kept term's size there.
class MandelDuhamel {
 public:
  MandelDuhamel(const Mandel& m, double t0, double sigma0, double shortest_lag)
      : m_(&m), t0_(t0), sigma0_(sigma0), t_(t0), sigma_(sigma0), integral_(m.terms_for(shortest_lag), 0.0) {
    const double rate = m.consolidation_coefficient() / (m.half_width() * m.half_width());
    for (std::size_t i = 0; i < integral_.size(); ++i) lambda_.push_back(m.roots()[i] * m.roots()[i] * rate);
  }
  /// Appends the sample (t, σ): σ linear from the last sample to this one; t must not decrease.
  void add(double t, double sigma) {
    detail::require(t >= t_, "MandelDuhamel::add: time " + detail::number(t) + " before the last sample's");
    const double dt = t - t_;
    if (dt > 0) {
      const double slope = (sigma - sigma_) / dt;
      for (std::size_t i = 0; i < integral_.size(); ++i) {
        const double lam = lambda_[i];
        integral_[i] = integral_[i] * std::exp(-lam * dt) + slope * -std::expm1(-lam * dt) / lam;
      }
    }
    t_ = t;
    sigma_ = sigma;
  }
  /// Pore pressure [Pa] at x (|x| ≤ a) at the time of the last sample.
  [[nodiscard]] double p(double x) const {
    double out = sigma0_ * m_->p_step(x, t_ - t0_);
    if (std::abs(x) >= m_->half_width()) return out;
    const double a = m_->half_width();
    double sum = 0;
    for (std::size_t i = 0; i < integral_.size(); ++i) {
      const double al = m_->roots()[i];
      sum += std::sin(al) / (al - std::sin(al) * std::cos(al)) * (std::cos(al * x / a) - std::cos(al)) * integral_[i];
    }
    return out + 2 * m_->initial_ratio() * sum;
  }
  [[nodiscard]] double time() const { return t_; }

 private:
  const Mandel* m_;
  double t0_, sigma0_, t_, sigma_;
  std::vector<double> integral_, lambda_;
};

}  // namespace sphmix::verification
