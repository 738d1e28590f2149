#pragma once
/// \file
/// One-dimensional consolidation of a saturated layer (Terzaghi, and Biot with compressible pore
/// water): the analytic reference the SPH consolidation runs are compared with
/// (physics.md §2 and §4).
///
/// Geometry and conventions:
/// - The layer has height H [m]; z [m] is the depth below the drained top (z = 0, excess pore
///   pressure p = 0), the base z = H is impermeable (∂p/∂z = 0). The side walls are smooth, so
///   the deformation is oedometric (1-D) and the skeleton modulus is the constrained modulus
///   M = λ + 2G.
/// - The load σ is the total vertical stress applied at the top, **compression positive** [Pa];
///   p is the **excess** pore pressure (compression positive) [Pa]; the settlement s is the
///   downward displacement of the top [m]. Grains are incompressible (Biot coefficient 1).
/// - Quasi-static: inertia is neglected, so the column's wave ringing after a sudden load
///   (physics.md §2, "Step loads ring") is not part of this solution.
///
/// Governing equation (mass balance of the water plus Darcy's law, σ spatially uniform):
///   S ∂p/∂t = (k/γ_w) ∂²p/∂z² + (1/M) dσ/dt,   S = n/K_f + 1/M  [1/Pa],
/// i.e. a diffusion equation with c_v = k/(γ_w S) [m²/s]. A step load σ at t = 0 makes the
/// undrained pore pressure p₀ = B σ with the loading efficiency B = 1/(M S) ∈ (0, 1], which then
/// diffuses out through the top:
///   p(z, t) = σ Σ_m (2B/M_m) sin(M_m z/H) exp(−M_m² T),  M_m = π(2m+1)/2,  T = c_v t/H²,
///   U(t) = 1 − Σ_m (2/M_m²) exp(−M_m² T)  (degree of consolidation),
///   s(t) = σ [s₀ + (s_∞ − s₀) U(t)],  s_∞ = H/M,  s₀ = H/(M + K_f/n) = (1 − B) H/M.
/// Terzaghi is the limit K_f → ∞ (pass +infinity): B = 1, s₀ = 0, c_v = k M/γ_w.
///
/// An arbitrary load history σ(t) (for instance the plate stress measured in a run, which lags
/// the servo target) is handled by Duhamel superposition, p = ∫ p_step(t − τ) dσ(τ), integrated
/// exactly over each linear piece of the recorded history: see LoadHistory (load_history.hpp)
/// and Biot1D::p.
///
/// Everything is in double precision on purpose: this is the reference the (possibly
/// single-precision) simulation is judged by, so it is not templated on the scalar type.

#include <sphmix/verification/load_history.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphmix::verification {

namespace detail {

/// A series term is dropped once its decay factor exp(−M_m² T) is below 1e-16, i.e. once
/// M_m² T ≥ ln(1e16): the rest of the series is then below double round-off of the sum.
inline constexpr double series_cutoff = 36.841361487904734;  // ln(1e16)

/// M_m = π(2m+1)/2, the eigenvalues of the drained-top / impermeable-base layer.
inline double eigenvalue(std::size_t m) { return std::numbers::pi * (2.0 * static_cast<double>(m) + 1.0) / 2.0; }

}  // namespace detail

/// The 1-D consolidation solution for one layer and material (see the file comment).
///
/// Accuracy: every series is summed until the decay factor of the next term is below 1e-16
/// (M_m² T ≥ ln 1e16, about (2/π)√(37/T)/2 terms), so results are accurate to round-off
/// (≈ 1e-15 relative) for T ≥ T_min = 3.73/N², N = max_terms() (T_min ≈ 5e-11 by default).
/// Below T_min the series is truncated at N terms. The omitted tail of the step response is
/// then bounded by Abel summation, |Δp_step| ≤ 4B/(π(2N+1) sin(πz/2H)) (≈ 2.4e-6 B at the
/// base, growing toward the drained top, where the exact profile is steepest), and
/// |ΔU| ≤ 2/(π²N). The Duhamel integrals are much less sensitive: the linear piece of the
/// history that ends at t is summed in closed form, a truncated piece of slope r errs by at most
/// 0.04 r H²/(c_v N²), and only jumps younger than T_min H²/c_v see the Gibbs bound above.
class Biot1D {
 public:
  /// Default cap on the number of series terms (see the class comment for its accuracy).
  static constexpr std::size_t default_max_terms = std::size_t{1} << 18;

  /// \param height              layer height H [m], > 0
  /// \param constrained_modulus M = λ + 2G of the skeleton [Pa], > 0
  /// \param fluid_bulk_modulus  K_f of the pore water [Pa], > 0; +infinity for Terzaghi
  /// \param porosity            n ∈ (0, 1]
  /// \param conductivity        hydraulic conductivity k [m/s], > 0 (Darcy: q = −(k/γ_w)∇p)
  /// \param unit_weight_water   γ_w = ρ̃_f g [N/m³], > 0
  Biot1D(double height, double constrained_modulus, double fluid_bulk_modulus, double porosity, double conductivity,
         double unit_weight_water)
      : height_(height),
        modulus_(constrained_modulus),
        fluid_modulus_(fluid_bulk_modulus),
        porosity_(porosity),
        conductivity_(conductivity),
        unit_weight_(unit_weight_water) {
    using detail::number;
    using detail::require;
    require(height > 0.0 && std::isfinite(height), "Biot1D: height must be > 0, got " + number(height));
    require(constrained_modulus > 0.0 && std::isfinite(constrained_modulus),
            "Biot1D: constrained modulus M must be > 0, got " + number(constrained_modulus));
    require(fluid_bulk_modulus > 0.0,
            "Biot1D: fluid bulk modulus K_f must be > 0 (infinity for Terzaghi), got " + number(fluid_bulk_modulus));
    require(porosity > 0.0 && porosity <= 1.0, "Biot1D: porosity must be in (0, 1], got " + number(porosity));
    require(conductivity > 0.0 && std::isfinite(conductivity),
            "Biot1D: conductivity k must be > 0, got " + number(conductivity));
    require(unit_weight_water > 0.0 && std::isfinite(unit_weight_water),
            "Biot1D: unit weight of water must be > 0, got " + number(unit_weight_water));
    // Written as ratios so that K_f = ∞ gives exactly S = 1/M, B = 1 and s₀ = 0.
    const double ratio = porosity * constrained_modulus / fluid_bulk_modulus;  // n M / K_f
    storage_ = (1.0 + ratio) / constrained_modulus;
    efficiency_ = 1.0 / (1.0 + ratio);
    cv_ = conductivity / (unit_weight_water * storage_);
  }

  [[nodiscard]] double height() const { return height_; }                     ///< H [m]
  [[nodiscard]] double constrained_modulus() const { return modulus_; }       ///< M [Pa]
  [[nodiscard]] double fluid_bulk_modulus() const { return fluid_modulus_; }  ///< K_f [Pa]
  [[nodiscard]] double porosity() const { return porosity_; }                 ///< n [-]
  [[nodiscard]] double conductivity() const { return conductivity_; }         ///< k [m/s]
  [[nodiscard]] double unit_weight_water() const { return unit_weight_; }     ///< γ_w [N/m³]

  /// Storage S = n/K_f + 1/M [1/Pa]: volume of water expelled per unit volume per unit rise of
  /// effective stress at constant total stress, the capacity term of the diffusion equation.
  [[nodiscard]] double storage() const { return storage_; }
  /// Consolidation coefficient c_v = k/(γ_w S) [m²/s].
  [[nodiscard]] double consolidation_coefficient() const { return cv_; }
  /// Loading efficiency B = 1/(M S) [-]: undrained pore pressure per unit step load (1 for
  /// Terzaghi; smaller when the water is compressible, since the skeleton then takes a share).
  [[nodiscard]] double loading_efficiency() const { return efficiency_; }
  /// Time factor T = c_v t/H² [-] of time t [s].
  [[nodiscard]] double time_factor(double t) const { return cv_ * t / (height_ * height_); }
  /// Undrained (immediate) settlement per unit load s₀ = H/(M + K_f/n) = (1 − B) H/M [m/Pa].
  [[nodiscard]] double initial_settlement() const { return (1.0 - efficiency_) * height_ / modulus_; }
  /// Drained (final) settlement per unit load s_∞ = H/M [m/Pa].
  [[nodiscard]] double final_settlement() const { return height_ / modulus_; }

  /// Cap on the number of series terms; raise it for accuracy at T below 3.73/N².
  [[nodiscard]] std::size_t max_terms() const { return max_terms_; }
  void set_max_terms(std::size_t n) {
    detail::require(n >= 1, "Biot1D::set_max_terms: need at least one term");
    max_terms_ = n;
  }

  /// Number of series terms needed at time factor `tf` = T: the smallest N with M_N² T ≥ ln 1e16,
  /// capped at max_terms() (also used for T ≤ 0, where the series does not converge).
  [[nodiscard]] std::size_t terms_for(double tf) const {
    if (!(tf > 0.0)) {
      return max_terms_;
    }
    // M_N ≥ √(L/T)  ⇔  N ≥ √(L/T)/π − 1/2.
    const double need = std::sqrt(detail::series_cutoff / tf) / std::numbers::pi - 0.5;
    if (!(need < static_cast<double>(max_terms_))) {
      return max_terms_;
    }
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(need)));
  }

  /// Excess pore pressure per unit step load applied at t = 0 [Pa/Pa] at depth z ∈ [0, H] [m]
  /// and time t [s]: p/σ = Σ_m (2B/M_m) sin(M_m z/H) exp(−M_m² T).
  /// Exactly 0 for t < 0 (not loaded yet) and at z = 0 (drained); B at t = 0 for z > 0, where
  /// the series converges only conditionally.
  [[nodiscard]] double p_step(double z, double t) const {
    check_depth(z, "p_step");
    detail::require(!std::isnan(t), "Biot1D::p_step: time is NaN");
    if (t < 0.0 || z == 0.0) {
      return 0.0;
    }
    if (t == 0.0) {
      return efficiency_;
    }
    const double tf = time_factor(t);
    const double zeta = z / height_;
    const std::size_t terms = terms_for(tf);
    double sum = 0.0;
    for (std::size_t m = 0; m < terms; ++m) {
      const double mm = detail::eigenvalue(m);
      sum += std::sin(mm * zeta) / mm * std::exp(-mm * mm * tf);
    }
    return 2.0 * efficiency_ * sum;
  }

  /// Degree of consolidation U(t) = 1 − Σ_m (2/M_m²) exp(−M_m² T) [-]: the fraction of the
  /// undrained mean excess pore pressure dissipated, U = 1 − p̄/(Bσ). 0 for t ≤ 0, → 1.
  [[nodiscard]] double degree_of_consolidation(double t) const {
    detail::require(!std::isnan(t), "Biot1D::degree_of_consolidation: time is NaN");
    if (t <= 0.0) {
      return 0.0;
    }
    const double tf = time_factor(t);
    const std::size_t terms = terms_for(tf);
    double sum = 0.0;
    for (std::size_t m = 0; m < terms; ++m) {
      const double mm = detail::eigenvalue(m);
      sum += 2.0 / (mm * mm) * std::exp(-mm * mm * tf);
    }
    return 1.0 - sum;
  }

  /// Settlement per unit step load applied at t = 0 [m/Pa]: s₀ + (s_∞ − s₀) U(t); 0 for t < 0.
  [[nodiscard]] double settlement_step(double t) const {
    detail::require(!std::isnan(t), "Biot1D::settlement_step: time is NaN");
    if (t < 0.0) {
      return 0.0;
    }
    const double s0 = initial_settlement();
    return s0 + (final_settlement() - s0) * degree_of_consolidation(t);
  }

  /// Excess pore pressure [Pa] at depth z ∈ [0, H] [m] and time t [s] under the load history
  /// `load` (Duhamel): p(z, t) = ∫ p_step(z, t − τ) dσ(τ), exact for the piecewise-linear σ.
  [[nodiscard]] double p(const LoadHistory& load, double z, double t) const {
    const double depth[1] = {z};
    return p_profile(load, depth, t).front();
  }

  /// p at several depths [m] at one time t [s]; the history is integrated once per mode, then
  /// each depth costs one sine per mode. Cost O(samples × modes) per call, where a sample of
  /// age a only enters the modes with M_m² c_v a/H² < ln 1e16.
  [[nodiscard]] std::vector<double> p_profile(const LoadHistory& load, std::span<const double> depths, double t) const {
    for (const double z : depths) {
      check_depth(z, "p");
    }
    const Modes md = modes(load, t);
    std::vector<double> out(depths.size(), 0.0);
    // 2B/M_m times the modal amplitude, shared by all depths.
    std::vector<double> coeff(md.v.size());
    for (std::size_t m = 0; m < md.v.size(); ++m) {
      coeff[m] = 2.0 * efficiency_ / detail::eigenvalue(m) * md.v[m];
    }
    const double tau = height_ * height_ / cv_;  // consolidation time scale H²/c_v [s]
    for (std::size_t i = 0; i < depths.size(); ++i) {
      const double zeta = depths[i] / height_;
      if (zeta == 0.0) {
        continue;  // drained boundary: exactly zero
      }
      // Closed forms of the slowly converging parts: the jump at t itself (P(z, 0) = B) and the
      // current slope's steady part, Σ (2/M_m³) sin(M_m ζ) = ζ − ζ²/2.
      double sum = efficiency_ * md.jump_now + efficiency_ * tau * md.slope_now * zeta * (1.0 - 0.5 * zeta);
      for (std::size_t m = 0; m < coeff.size(); ++m) {
        sum += coeff[m] * std::sin(detail::eigenvalue(m) * zeta);
      }
      out[i] = sum;
    }
    return out;
  }

  /// Settlement of the top [m] at time t [s] under the load history `load` (Duhamel):
  /// s(t) = ∫ s_step(t − τ) dσ(τ) with s_step(u) = s_∞ − (s_∞ − s₀) Σ_m (2/M_m²) exp(−M_m² c_v u/H²).
  [[nodiscard]] double settlement(const LoadHistory& load, double t) const { return response(load, t).settlement; }

  /// Depth-averaged excess pore pressure (1/H)∫₀ᴴ p dz [Pa] at time t [s] under `load`:
  /// ∫₀¹ sin(M_m ζ) dζ = 1/M_m (cos M_m = 0) and ∫₀¹ (ζ − ζ²/2) dζ = 1/3, so
  /// p̄ = B [J₀ + r₀ H²/(3 c_v) + Σ_m (2/M_m²) v_m], the same modal sum as the settlement's.
  [[nodiscard]] double mean_pressure(const LoadHistory& load, double t) const {
    return response(load, t).mean_pressure;
  }

  /// Water drained through the top per unit area [m] by time t [s] under `load`: the pore
  /// volume lost (the settlement, grains incompressible) less what the compressed water still
  /// holds, s(t) − (n/K_f) H p̄(t). With compressible water the two differ until the excess
  /// pressure has gone: an undrained load drains nothing (s₀ = n H B σ/K_f), and for the paper's
  /// c_f = 97.5 m/s the water still holds about 1.5 % of the settlement volume at 10 s.
  [[nodiscard]] double drained_volume(const LoadHistory& load, double t) const {
    return response(load, t).drained_volume;
  }

  /// The three above from one pass over the history (each costs O(samples × modes)).
  struct TopResponse {
    double settlement;      ///< [m]
    double mean_pressure;   ///< [Pa]
    double drained_volume;  ///< [m]
  };
  [[nodiscard]] TopResponse response(const LoadHistory& load, double t) const { return top(load, t, modes(load, t)); }

  /// What response(load, t, cache) keeps between calls: the history cut into blocks of
  /// block_samples samples, each block's events reduced to modal amplitudes at the block's end.
  class ResponseCache {
   public:
    ResponseCache() = default;
    /// Samples per block.
    static constexpr std::size_t block_samples = 64;
    /// Blocks reduced so far.
    [[nodiscard]] std::size_t blocks() const { return blocks_.size(); }

   private:
    friend class Biot1D;
    struct Block {
      double time;            // the end of the block's last piece [s]
      std::vector<double> a;  // modal amplitudes of its events at `time`, as many modes as asked for
    };
    std::vector<Block> blocks_;
    std::size_t seen_ = 0;                // samples of the history at the last call
    LoadHistory::Sample last_{0.0, 0.0};  // and the last of them (a check that it only grew)
  };

  /// response(load, t) for a history that grows (LoadHistory::add), as a run's history rows ask
  /// for it. The events of each complete block of samples are summed once into modal amplitudes
  /// at the block's end, kept in `cache`; a call then decays those to t and sums only the
  /// events of the samples after the last complete block, O(blocks + block_samples × modes)
  /// instead of O(all samples × modes) (which made the reference quadratic in the length of a
  /// run). The result equals response(load, t) to round-off and depends on load and t alone,
  /// not on the calls before (the blocks are fixed by the sample index), so a restarted run
  /// reproduces it bit for bit. A history shorter than at the last call, or whose sample that
  /// was last then has changed, drops the cache (the same result, at the full cost once).
  ///
  /// Events younger than `short_time_factor` H²/c_v are summed in the short-time form instead
  /// of the modes: while c_v a/H² ≤ T_s the base is not felt, and 1 − U(a) = 1 − 2√(c_v a/π)/H
  /// to within the image terms, O(e^{−1/T_s}) (e^{−50} for T_s = 0.02). The older events enter
  /// the modes as the history up to t − a_s decayed over a_s, which only the first
  /// terms_for(T_s) modes (14) survive. So a row costs O(blocks × 14 + young samples) however
  /// small c_v t/H² is; summed in modes alone, a layer with k = 1e-6 m/s needed some 10⁴ modes
  /// a row.
  [[nodiscard]] TopResponse response(const LoadHistory& load, double t, ResponseCache& cache) const {
    detail::require(!std::isnan(t), "Biot1D: time is NaN");
    const Samples s = load.samples();
    if (s.empty() || t < s.front().time) return top_from_sum(load, t, 0.0);
    const double young = short_time_factor * height_ * height_ / cv_;
    const double split = t - young;
    double sum = 0.0;
    if (split >= s.front().time) {
      const std::size_t terms = terms_for(short_time_factor);
      const Modes md = modes(load, split, cache, terms);
      const double rate = cv_ / (height_ * height_);
      for (std::size_t m = 0; m < terms; ++m) {
        const double mm = detail::eigenvalue(m);
        const double lambda = mm * mm * rate;
        // The full modal amplitude at split (the closed-form parts put back), decayed to t.
        const double a = (m < md.v.size() ? md.v[m] : 0.0) + md.jump_now + md.slope_now / lambda;
        sum += 2.0 / (mm * mm) * a * std::exp(-lambda * young);
      }
    }
    return top_from_sum(load, t, sum + short_time_sum(s, t, split));
  }

  /// T_s of response(load, t, cache): events younger than T_s H²/c_v take the short-time form.
  static constexpr double short_time_factor = 0.02;

 private:
  /// The history reduced to modal amplitudes at time t, so that
  ///   p = B J₀ + B (H²/c_v) r₀ (ζ − ζ²/2) + Σ_m (2B/M_m) sin(M_m ζ) v_m,
  /// where J₀ is the jump at t itself and r₀ the slope of the piece ending at t. With
  /// λ_m = M_m² c_v/H², each past event of age a contributes to v_m
  ///   jump J:                          J e^{−λ a}
  ///   linear piece, slope r, length Δ: r e^{−λ a} (1 − e^{−λΔ})/λ   (a: age of its end)
  ///   the piece ending at t:           −r₀ e^{−λ a}/λ               (a: age of its start)
  /// The last line is what remains of ∫ r₀ e^{−λ(t−τ)} dτ once its 1/λ part, whose sum over m
  /// converges only like 1/M_m³, has been moved into the closed form.
  struct Modes {
    double jump_now = 0.0;
    double slope_now = 0.0;
    std::vector<double> v;
  };

  enum class Kind { jump, piece, current };
  struct Event {
    double age;     // [s], > 0
    double length;  // Δ of a piece [s]
    double weight;  // J [Pa] or r [Pa/s]
    Kind kind;
  };

  [[nodiscard]] TopResponse top(const LoadHistory& load, double t, const Modes& md) const {
    // Σ (2/M_m²)/λ_m = (H²/c_v) Σ 2/M_m⁴ = H²/(3 c_v): closed form of the current slope's part.
    double sum = md.jump_now + md.slope_now * height_ * height_ / (3.0 * cv_);
    for (std::size_t m = 0; m < md.v.size(); ++m) {
      const double mm = detail::eigenvalue(m);
      sum += 2.0 / (mm * mm) * md.v[m];
    }
    return top_from_sum(load, t, sum);
  }

  // The events after `split` (and the part after it of a piece across it) in the short-time
  // form: each contributes its load times the mean fraction still in the layer,
  //   jump J at age a:                  J (1 − κ√a),  κ = 2√(c_v/π)/H,
  //   piece of slope r over ages [a₁, a₂]: r [(a₂ − a₁) − (2/3) κ (a₂^{3/2} − a₁^{3/2})],
  // with a₂^{3/2} − a₁^{3/2} = (a₂ − a₁)(a₂ + √(a₁a₂) + a₁)/(√a₂ + √a₁), free of cancellation.
  [[nodiscard]] double short_time_sum(std::span<const LoadHistory::Sample> s, double t, double split) const {
    const double kappa = 2.0 * std::sqrt(cv_ / std::numbers::pi) / height_;
    auto piece = [&](double r, double lo, double hi) {  // the part [lo, hi] of a piece, times in s
      const double a1 = t - hi, a2 = t - lo;
      const double r1 = std::sqrt(a1), r2 = std::sqrt(a2);
      const double d = a2 - a1;
      return r * (d - (2.0 / 3.0) * kappa * d * (a2 + r1 * r2 + a1) / (r2 + r1));
    };
    double sum = 0.0;
    for (std::size_t jj = samples_until(s, t); jj-- > 0;) {
      const bool has_piece = jj + 1 < s.size() && s[jj].time < s[jj + 1].time;
      const double r = has_piece ? (s[jj + 1].stress - s[jj].stress) / (s[jj + 1].time - s[jj].time) : 0.0;
      if (s[jj].time <= split) {
        if (has_piece && s[jj + 1].time > split) sum += piece(r, split, std::min(s[jj + 1].time, t));
        break;
      }
      if (has_piece && s[jj].time < t) sum += piece(r, s[jj].time, std::min(s[jj + 1].time, t));
      const double jump = jump_at(s, jj);
      if (jump != 0.0) sum += jump * (1.0 - kappa * std::sqrt(t - s[jj].time));
    }
    return sum;
  }

  // settlement, mean pressure and drained volume from Σ = p̄/B.
  [[nodiscard]] TopResponse top_from_sum(const LoadHistory& load, double t, double sum) const {
    const double s0 = initial_settlement();
    const double sf = final_settlement();
    TopResponse r{};
    r.settlement = sf * load.stress(t) - (sf - s0) * sum;
    r.mean_pressure = efficiency_ * sum;
    r.drained_volume = r.settlement - porosity_ / fluid_modulus_ * height_ * r.mean_pressure;
    return r;
  }

  void check_depth(double z, const char* where) const {
    detail::require(z >= 0.0 && z <= height_, std::string("Biot1D::") + where + ": depth " + detail::number(z) +
                                                  " is outside [0, H = " + detail::number(height_) + "]");
  }

  using Samples = std::span<const LoadHistory::Sample>;

  // The jump at sample jj: from 0 at the first sample, else from an equal-time predecessor.
  static double jump_at(Samples s, std::size_t jj) {
    if (jj == 0) return s[0].stress;
    return s[jj].time == s[jj - 1].time ? s[jj].stress - s[jj - 1].stress : 0.0;
  }

  // Number of samples with time ≤ t.
  static std::size_t samples_until(Samples s, double t) {
    return static_cast<std::size_t>(
        std::upper_bound(s.begin(), s.end(), t, [](double x, const LoadHistory::Sample& a) { return x < a.time; }) -
        s.begin());
  }

  // The events seen at time t of the first k samples (those with time ≤ t), newest first, so
  // that their ages do not decrease and each mode can stop at the first event old enough to
  // have decayed below round-off; the jump at t and the slope of the piece ending at t go to
  // md. Events are numbered 2 jj (the jump at sample jj) and 2 jj + 1 (the piece from sample jj
  // to jj + 1); those numbered below `from` are left out (already in a ResponseCache).
  static void collect(Samples s, double t, std::size_t k, std::size_t from, Modes& md, std::vector<Event>& events) {
    for (std::size_t jj = k; jj-- > from / 2;) {
      // The piece from sample jj to jj + 1 (clipped at t), if it has started and has length.
      if (2 * jj + 1 >= from && jj + 1 < s.size() && s[jj].time < s[jj + 1].time && s[jj].time < t) {
        const double r = (s[jj + 1].stress - s[jj].stress) / (s[jj + 1].time - s[jj].time);
        const double end = std::min(s[jj + 1].time, t);
        if (end == t) {
          md.slope_now = r;
          events.push_back({t - s[jj].time, 0.0, r, Kind::current});
        } else {
          events.push_back({t - end, end - s[jj].time, r, Kind::piece});
        }
      }
      const double jump = 2 * jj >= from ? jump_at(s, jj) : 0.0;
      if (jump != 0.0) {
        if (s[jj].time == t) {
          md.jump_now += jump;
        } else {
          events.push_back({t - s[jj].time, 0.0, jump, Kind::jump});
        }
      }
    }
  }

  // v[m] += the contributions of `events` (newest first) to mode m, for m in [first, v.size()).
  void add_events(const std::vector<Event>& events, std::vector<double>& v, std::size_t first) const {
    const double rate = cv_ / (height_ * height_);  // λ_m = M_m² rate [1/s]
    for (std::size_t m = first; m < v.size(); ++m) {
      const double mm = detail::eigenvalue(m);
      const double lambda = mm * mm * rate;
      const double max_age = detail::series_cutoff / lambda;
      double sum = 0.0;
      for (const Event& e : events) {
        if (e.age > max_age) {
          break;  // this and all older events have decayed below 1e-16 in this mode
        }
        const double decay = std::exp(-lambda * e.age);
        switch (e.kind) {
          case Kind::jump:
            sum += e.weight * decay;
            break;
          case Kind::piece:
            // ∫ over the piece of e^{−λ(t−τ)} dτ, with expm1 so that short pieces keep accuracy.
            sum += e.weight * decay * (-std::expm1(-lambda * e.length)) / lambda;
            break;
          case Kind::current:
            sum -= e.weight * decay / lambda;
            break;
        }
      }
      v[m] += sum;
    }
  }

  [[nodiscard]] Modes modes(const LoadHistory& load, double t) const {
    detail::require(!std::isnan(t), "Biot1D: time is NaN");
    Modes md;
    const Samples s = load.samples();
    if (s.empty() || t < s.front().time) {
      return md;
    }
    std::vector<Event> events;
    const std::size_t k = samples_until(s, t);  // ≥ 1 here
    events.reserve(2 * k);
    collect(s, t, k, 0, md, events);
    if (events.empty()) {
      return md;
    }
    const double rate = cv_ / (height_ * height_);
    md.v.assign(terms_for(rate * events.front().age), 0.0);
    add_events(events, md.v, 0);
    return md;
  }

  // modes(load, t) through a cache (see response(load, t, cache)). Block b holds the events
  // of samples [b S, (b + 1) S) (S = block_samples; collect's numbering 2 b S to 2 (b + 1) S),
  // and is complete at t when the end of its last piece, sample (b + 1) S, is before t: all its
  // events are then past. The samples after the last complete block are summed as modes(load,
  // t) sums them all. The number of modes is what modes(load, t) would take, at most `cap`
  // (response(load, t, cache) needs only the modes that outlive its short-time window).
  [[nodiscard]] Modes modes(const LoadHistory& load, double t, ResponseCache& c,
                            std::size_t cap = std::numeric_limits<std::size_t>::max()) const {
    detail::require(!std::isnan(t), "Biot1D: time is NaN");
    Modes md;
    const Samples s = load.samples();
    if (s.empty() || t < s.front().time) {
      return md;
    }
    constexpr std::size_t S = ResponseCache::block_samples;
    const bool grew =
        s.size() >= c.seen_ &&
        (c.seen_ == 0 || (s[c.seen_ - 1].time == c.last_.time && s[c.seen_ - 1].stress == c.last_.stress));
    if (!grew) {
      c = ResponseCache{};
    }
    c.seen_ = s.size();
    c.last_ = s.back();
    std::size_t complete = 0;
    while ((complete + 1) * S < s.size() && s[(complete + 1) * S].time < t) ++complete;
    while (c.blocks_.size() < complete) c.blocks_.push_back({s[(c.blocks_.size() + 1) * S].time, {}});

    std::vector<Event> events;
    const std::size_t k = samples_until(s, t);
    events.reserve(2 * (k - std::min(k, complete * S)));
    collect(s, t, k, 2 * complete * S, md, events);
    if (events.empty() && complete == 0) {
      return md;
    }
    const double rate = cv_ / (height_ * height_);
    const double newest = events.empty() ? t - c.blocks_[complete - 1].time : events.front().age;
    const std::size_t terms = std::min(cap, terms_for(rate * newest));
    md.v.assign(terms, 0.0);
    for (std::size_t b = 0; b < complete; ++b) {
      ResponseCache::Block& block = c.blocks_[b];
      const double age = t - block.time;  // > 0
      // Modes in which the whole block has decayed below round-off by now are left out.
      const std::size_t need = std::min(terms, terms_for(rate * age));
      if (block.a.size() < need) reduce_block(block, s, b * S, need);
      for (std::size_t m = 0; m < need; ++m) {
        const double mm = detail::eigenvalue(m);
        md.v[m] += block.a[m] * std::exp(-mm * mm * rate * age);
      }
    }
    add_events(events, md.v, 0);
    return md;
  }

  // Modes [a.size(), terms) of the block whose first sample is `first`, from its events.
  void reduce_block(ResponseCache::Block& block, Samples s, std::size_t first, std::size_t terms) const {
    const std::size_t from = block.a.size();
    block.a.resize(terms, 0.0);
    std::vector<Event> past;  // newest first, ages at the block's end
    for (std::size_t jj = first + ResponseCache::block_samples; jj-- > first;) {
      if (s[jj].time < s[jj + 1].time) {
        const double length = s[jj + 1].time - s[jj].time;
        past.push_back({block.time - s[jj + 1].time, length, (s[jj + 1].stress - s[jj].stress) / length, Kind::piece});
      }
      const double jump = jump_at(s, jj);
      if (jump != 0.0) past.push_back({block.time - s[jj].time, 0.0, jump, Kind::jump});
    }
    add_events(past, block.a, from);
  }

  double height_;
  double modulus_;
  double fluid_modulus_;
  double porosity_;
  double conductivity_;
  double unit_weight_;
  double storage_ = 0.0;
  double efficiency_ = 0.0;
  double cv_ = 0.0;
  std::size_t max_terms_ = default_max_terms;
};

}  // namespace sphmix::verification
