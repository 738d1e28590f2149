#pragma once
/// \file
/// The skeleton's terms: elastic effective-stress rate, its divergence, and the artificial
/// stress against tensile pairing.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/core/positive_part.hpp>
#include <sphmix/kernel/power_weight.hpp>
#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace sphmix {
namespace terms {

/// Elastic effective-stress rate from the constitutive law (eq. 21–22 with Jaumann rotation).
struct EffectiveStressRate {
  static constexpr const char* name = "effective stress rate";
  static constexpr TermHooks hooks = TermHooks::none;
  template <class M>
  void accumulate(M& m) const {
    const auto& s = m.soil.template get<field::EffectiveStress>();
    parallel_for(m.soil.owned_size(),
                 [&](index_t i) { m.soil_dstress[i] += m.soil_law.stress_rate(s[i], m.soil_vel_grad[i]); });
  }
};

/// Divergence of the effective stress, symmetric form of eq. 14 with each particle's own kernel
/// correction (Bonet & Lok 1999, the variationally consistent form):
///   dv_i/dt += Σ_j m_j (σ′_i L_i/ρ_i² + σ′_j L_j/ρ_j²) · ∇_i W_ij.
/// The pair term is antisymmetric (momentum is conserved exactly), and it is the adjoint of the
/// corrected velocity gradient ∇v_i = Σ_j V_j (v_j − v_i) ⊗ L_i ∇_i W_ij that drives the stress
/// rate, so the work the stresses do on the particles is the strain energy they store: the
/// semi-discrete elastic system conserves energy. With the pair-averaged ½(L_i + L_j)(σ′_i/ρ_i²
/// + σ′_j/ρ_j²) used before (the same where L_i = L_j, in the interior) it does not where
/// supports are truncated, and a free elastic block grew zero-stress modes from round-off: a
/// 1 × 0.5 × 0.6 m block at Δd = 0.1 m went from 1e-6 m/s to 1 m/s in 0.3 s (about 54 /s; 11 /s
/// at the corners of a 2-D block), which made a 3-D block creep and bounce on an incline. In the
/// interior, with L uniform, it removes the kernel's lattice-moment bias (about 3.6 % at
/// h = 1.2 Δd) as the pair average did. The water's pressure forces keep the pair average.
struct EffectiveStressDivergence {
  static constexpr const char* name = "effective stress divergence";
  static constexpr TermHooks hooks = TermHooks::none;
  template <class M>
  void accumulate(M& m) const {
    constexpr int D = M::dim;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& rho = m.soil.template get<field::Density>();
    const auto& s = m.soil.template get<field::EffectiveStress>();
    // σ′L/ρ² once per particle (owned and halo).
    auto& sl = m.scratch.mat_a;
    sl.resize(m.soil.size());
    parallel_for(
        m.soil.size(),
        [&](index_t j) { sl[j] = s[j].template topLeftCorner<D, D>() * m.soil_correction[j] / (rho[j] * rho[j]); },
        kParallelMinCheap);
    const auto& x = m.soil.template get<field::Position>();
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      m.soil_soil.for_each(i, x, x,
                           [&](const auto& pr) { acc.noalias() += ms[pr.j] * (sl[i] + sl[pr.j]) * pr.grad(); });
      m.soil_acc[i] += acc;
    });
  }
};

/// Which pair weight SoilArtificialStress uses (f = W(r)/W(Δd), ϑ = W(0)/W(Δd)):
///  - paper:        f^ϑ over the whole support (Gray, Monaghan & Swift 2001, the paper's eq.);
///  - lattice_free: f^ϑ − 1 for r < Δd and 0 for r ≥ Δd, a repulsion of pairs closer than the
///                  lattice spacing only.
enum class ArtificialStressForm { paper, lattice_free };

/// Artificial stress for the skeleton against the tensile instability (Gray, Monaghan & Swift
/// 2001): tensile principal effective stresses σ_k > 0 get R_k = −ε σ_k/ρ², rotated back to the
/// axes, and dv_i/dt += Σ_j m_j g(r_ij) (R_i + R_j) · ∇_i W_ij, g as ArtificialStressForm says.
/// Every pair force is antisymmetric (momentum is conserved exactly).
///
/// Why lattice_free exists. With the paper's g = f^ϑ the sum over a lattice cancels only
/// where the support is complete: at a free surface under tension it leaves a net outward
/// force on an undisturbed lattice, ε × O(σ/Δd) per unit volume of the outer rows. Mandel's
/// drained free side is such a surface (σ′_xx = p > 0 there): +371 N/m on the outer columns at
/// Δd = 0.25 m, a lateral tension of ≈ 0.12 p₀ across the strip, and centre pressures 5.4–5.9 %
/// of p₀ off the series (docs/validation.md). g = f^ϑ − 1 below Δd and 0 beyond is zero on the
/// initial lattice (nearest neighbours at Δd, the rest farther), so no force there, at a surface
/// or not, and none on a lattice stretched along its tensile axes; a uniformly strained lattice
/// feels only pairs compressed below Δd, a force of order ε ϑ|strain| of the paper's (and none
/// when those pairs lie along a compressive principal axis, as in Mandel's and any lattice
/// aligned with its principal axes, since R has no component there). Mandel then meets the 5 %
/// bound by a wide margin (≈ 1 % of p₀), as with the artificial stress switched off.
///
/// ε = 1 for lattice_free, not the paper's 0.2. Measured in tests/physics/test_artificial_stress.cpp
/// (a dry periodic block at Δd = 0.1 m, h = 1.2 Δd, uniform tension σ′ = σI, σ = 2·10⁴–10⁶ Pa,
/// positions jittered by 10⁻³ Δd, 0.3 s): without artificial stress the lattice pairs up (the
/// smallest neighbour distance falls to 0.96–0.49 Δd); the paper's form needs ε ≈ 0.3–0.4 to
/// hold it with this kernel and the Bonet–Lok stress divergence (at ε = 0.2 the distance still
/// falls to 0.93 Δd at 10⁵ Pa, and ε ≥ 0.7 blows up); lattice_free acts on approaching pairs
/// only, so it gives about half the restoring stiffness per ε about the lattice (one side of
/// r = Δd) and needs ε ≈ 0.7: ε = 1 holds the lattice at 0.998 Δd at every tension tried,
/// with particle speeds 10⁻⁴ m/s against 10⁻² m/s for the paper's form.
///
/// The default is still the paper's term (ε = 0.2, g = f^ϑ): the consolidation case and every
/// other validated case were measured with it, and the consolidation case does feel it (its
/// loading transient puts rows under brief tension: with lattice_free its 0.5 s error moves
/// from 0.92 to 1.23 % of the load). The Mandel case uses lattice_free(). Making lattice_free
/// the default needs the validation tables run again (an open item, docs/validation.md).
struct SoilArtificialStress {
  static constexpr const char* name = "soil artificial stress";
  static constexpr TermHooks hooks = TermHooks::none;
  double epsilon = 0.2;
  ArtificialStressForm form = ArtificialStressForm::paper;

  /// The paper's term: g = f^ϑ over the support, ε = 0.2 (the default).
  static SoilArtificialStress paper() { return {0.2, ArtificialStressForm::paper}; }
  /// No force on an undisturbed lattice: g = f^ϑ − 1 below Δd, ε = 1 (see above).
  static SoilArtificialStress lattice_free() { return {1.0, ArtificialStressForm::lattice_free}; }

  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    constexpr int D = M::dim;
    const auto& mass = m.soil.template get<field::Mass>();
    const auto& rho = m.soil.template get<field::Density>();
    const auto& s = m.soil.template get<field::EffectiveStress>();
    const index_t nall = m.soil.size();
    auto& rt = m.scratch.mat_a;
    auto& active = m.scratch.flag_a;
    rt.resize(nall);
    active.assign(nall, 0);
    parallel_for(nall, [&](index_t i) {
      const Mat<D, T> si = s[i].template topLeftCorner<D, D>();
      rt[i].setZero();
      // Cheap test first: every eigenvalue lies in a Gershgorin disc, so if no disc reaches
      // above zero there is no tensile principal stress and no eigen-solve is needed.
      T gersh = -std::numeric_limits<T>::infinity();
      for (int r = 0; r < D; ++r) gersh = std::max(gersh, si(r, r) + (si.row(r).cwiseAbs().sum() - std::abs(si(r, r))));
      if (gersh <= T(0)) return;
      // R = −ε S₊/ρ² (S₊ the tensile part, in closed form: core/positive_part.hpp).
      const Mat<D, T> tensile = positive_part(si);
      if (!(tensile.cwiseAbs().maxCoeff() > T(0))) return;
      rt[i] = (-T(epsilon) / (rho[i] * rho[i])) * tensile;
      active[i] = 1;
    });
    if (std::find(active.begin(), active.end(), char(1)) == active.end()) return;
    const T wdd = m.kernel.value(m.params.spacing);
    // g = f^ϑ from the table (KernelPowerWeight): std::pow per pair was most of this term's cost.
    m.tensile_weight.prepare(m.kernel, m.params.spacing);
    const auto& weight = m.tensile_weight;
    const auto& x = m.soil.template get<field::Position>();
    const auto& list = m.soil_soil;
    constexpr int chunk = KernelPowerWeight<T>::batch;
    // Row i a chunk at a time: first the pairs that can have a force, gathered without a
    // branch (a branch per pair mispredicts on the pairs beyond the support, a quarter of the
    // list, and on the tensile neighbours of a particle without tension), then their squared
    // distances, their weights in one batch and the forces. The pairs left out add an exact
    // zero in the pair sum: ∇W = 0 beyond the support (f = 0), R_i + R_j = 0 where neither end
    // is in tension, and i itself has x_ii = 0; skipping an exact zero leaves a sum that starts
    // at +0 unchanged (it can never become −0), so the bits are those of adding every pair.
    auto rows = [&]<bool paper>(std::bool_constant<paper>) {
      parallel_for(m.soil.owned_size(), [&](index_t i) {
        alignas(64) T v[chunk], fs[chunk];
        index_t js[chunk];
        typename M::vec xs[chunk];
        const int ai = active[i] != 0;
        // Neither i nor any neighbour in tension (most particles, where few are): one look at
        // the neighbour indices and no pair loop.
        if (!ai) {
          bool any = false;
          list.for_each(i, [&](const auto& pr) { any = any || active[pr.j]; });
          if (!any) return;
        }
        const typename M::vec xi = x[i];
        typename M::vec acc = M::vec::Zero();
        for (index_t k0 = list.begin(i), e = list.end(i); k0 < e; k0 += chunk) {
          const int len = int(std::min<index_t>(chunk, e - k0));
          list.prefetch(k0 + 4 * chunk, chunk);
          int n = 0;
          for (int c = 0; c < len; ++c) {
            const auto& pr = list[k0 + c];
            const typename M::vec xij = xi - x[pr.j];
            js[n] = pr.j;
            fs[n] = pr.f;
            xs[n] = xij;
            v[n] = xij.squaredNorm();
            // paper: f^ϑ wherever ∇W ≠ 0; lattice_free: f^ϑ − 1 for r < Δd only (W decreases with r).
            const int near = paper ? int(pr.f != T(0)) : int(pr.w > wdd);
            n += near & (ai | int(active[pr.j] != 0));
          }
          if (n == 0) continue;
          weight.evaluate(v, n);
          for (int c = 0; c < n; ++c) {
            const index_t j = js[c];
            const T fn = paper ? v[c] : v[c] - T(1);
            const typename M::vec grad = fs[c] * xs[c];
            acc += mass[j] * fn * (rt[i] + rt[j]) * grad;
          }
        }
        m.soil_acc[i] += acc;
      });
    };
    if (form == ArtificialStressForm::paper) {
      rows(std::true_type{});
    } else {
      rows(std::false_type{});
    }
  }
};

}  // namespace terms
}  // namespace sphmix
