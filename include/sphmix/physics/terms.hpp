#pragma once
/// \file
/// Force and rate terms of the two-phase mixture (the paper's section 3), one policy each.
///
/// A term is a value type with `accumulate(m)`, adding its share to the rate arrays of a
/// Mixture `m` (gather loops over owned particles, halo particles as neighbours). A term may
/// also provide `time_step_limit(m)` (the largest stable Δt it allows) and
/// `implicit_update(m, dt, v_soil, v_water)` (a velocity correction applied after the explicit
/// kick to the owned particles' entries of v_soil, v_water, used by the implicit drag). Sign convention: σ′ tension positive, p compression
/// positive. i, j: soil; a, b: water; V = m/ρ.
///
/// Every soil–water interaction is evaluated pairwise with the same expression from both
/// sides (x_ia = −x_ai exactly, so ∇_i W_ia = −∇_a W_ai bit for bit), so the pair exerts equal
/// and opposite forces and the total momentum is conserved to round-off.

#include <sphmix/physics/mixture.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace sphmix {

/// What a force or rate term must provide to take part in a stepping policy over M.
template <class Term, class M>
concept ForceTerm = requires(const Term& t, M& m) {
  { t.accumulate(m) };
  { Term::name } -> std::convertible_to<const char*>;
};

namespace terms {

/// Mass (eq. 4, 5, 12 first part) and porosity (eq. 13) rates:
///   dρ_s/dt = −ρ_s ∇·v_s,  dn/dt = (1 − n) ∇·v_s,  dρ_a/dt = −ρ_a ∇·v_a,
/// with the kernel-corrected divergences (Mixture::update_kinematics). The paper's eq. 12
/// writes the water's as Σ_b m_b v_ab · ∇_a W_ab; on a lattice at h = 1.2 Δd that sum is
/// about 3.6 % short of the divergence (the kernel's lattice moment), which would stiffen the
/// undrained response, so sphmix uses the corrected one for both phases. Soil density and
/// porosity use the same divergence, so ρ_s = (1 − n) ρ̃_s is kept to round-off.
struct MassAndPorosity {
  static constexpr const char* name = "mass and porosity rates";
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    const auto& rho_s = m.soil.template get<field::Density>();
    const auto& n_s = m.soil.template get<field::Porosity>();
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      m.soil_drho[i] += -rho_s[i] * m.soil_div[i];
      m.soil_dn[i] += (T(1) - n_s[i]) * m.soil_div[i];
    });
    const auto& rho_w = m.water.template get<field::Density>();
    parallel_for(
        m.water.owned_size(), [&](index_t a) { m.water_drho[a] += -rho_w[a] * m.water_div[a]; }, kParallelMinCheap);
  }
};

/// Which δ-SPH diffusion: the paper's ψ_ab (eq. 12) or Antuono et al.'s corrected form that
/// subtracts the renormalised gradients and so leaves linear (e.g. hydrostatic) profiles alone.
enum class DiffusionForm { paper, antuono };

/// δ-SPH density diffusion on the water, applied to the *intrinsic* density ρ̃ = ρ_f/n so that
/// porosity gradients do not diffuse into spurious pressure, and to its non-hydrostatic part
/// ρ̃* = q(ρ̃) − ρ̃₀ g·x/c_f², with q(ρ̃) = ρ̃ − ρ̃₀ + O((ρ̃ − ρ̃₀)²) the measure of density that
/// is exactly linear in depth at hydrostatic rest (rest_linear; the idea of removing the
/// hydrostatic density is Fourtakas et al. 2019's), so that water at rest under gravity is left
/// at rest:
///   dρ_a/dt += n_a δ h c_f Σ_b V_b ψ_ab · ∇_a W_ab,  ψ_ab = [2(ρ̃*_a − ρ̃*_b) − c_ab] x_ab/|x_ab|²,
/// with c_ab = 0 (paper) or (⟨∇ρ̃*⟩_a + ⟨∇ρ̃*⟩_b)·x_ab (Antuono). Without gravity ρ̃* = ρ̃ − const
/// and this is the plain form.
/// Ghosts: behind an impermeable wall a halo particle's ρ̃ is taken from its own pressure (which
/// the wall extrapolated hydrostatically), not the density copied from its source, so that the
/// ghost field continues the fluid's at rest; with the copied density a column at rest next to
/// a wall diffused density across it and drifted. Behind a drained wall the ghost keeps its
/// source's ρ̃*, so that the diffusion carries nothing through it: the p = 0 condition there is
/// the momentum equation's (antisymmetric ghost pressures), and a ghost density ρ̃(−p) made
/// δ-SPH drain density too (in the consolidation case the outflow then fell 1.6 % short of the
/// pore-volume loss, against 0.75 % with the copy). Halo gradients are their sources' reflected.
struct DensityDiffusion {
  static constexpr const char* name = "delta-SPH density diffusion";
  double delta = 0.1;
  DiffusionForm form = DiffusionForm::antuono;

  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    const index_t nall = m.water.size();
    const index_t nown = m.water.owned_size();
    const auto& x = m.water.template get<field::Position>();
    const auto& p = m.water.template get<field::Pressure>();
    const T cf = m.water_eos.sound_speed();
    const vec gh = m.water_eos.reference_density() / (cf * cf) * m.params.gravity;  // ∇ρ̃_H
    // Without gravity the rest state is uniform and ρ̃ itself is the linear measure.
    const bool gravity = m.params.gravity.squaredNorm() > T(0);
    auto measure = [&](T rho) { return gravity ? rest_linear(m.water_eos, rho) : rho; };
    auto& rt = m.scratch.scalar_b;
    rt.resize(nall);
    for (index_t a = 0; a < nown; ++a) rt[a] = measure(m.intrinsic_water_density(a)) - gh.dot(x[a]);
    for (index_t k = 0; k < m.water_halo.source.size(); ++k) {
      const index_t g = nown + k;
      const bool drained = (m.water_halo.planes[k] & m.permeable_planes) != 0u;
      rt[g] = drained ? rt[m.water_halo.source[k]] : measure(m.water_eos.density(p[g])) - gh.dot(x[g]);
    }
    auto& grad = m.scratch.vec_a;
    if (form == DiffusionForm::antuono) {
      // Renormalised gradient of ρ̃* for owned particles; halo copies take their source's.
      grad.assign(nall, vec::Zero());
      parallel_for(nown, [&](index_t a) {
        vec g = vec::Zero();
        m.water_water.for_each(a, [&](const auto& pr) {
          const index_t b = pr.j;
          g += m.water_volume[b] * (rt[b] - rt[a]) * pr.grad();
        });
        grad[a] = m.water_correction[a] * g;
      });
      M::extend_to_halo(grad, nown, m.water_halo);
    }
    const T coef = T(delta) * m.kernel.h() * cf;
    const auto& nw = m.water.template get<field::Porosity>();
    const T eps2 = T(0.01) * m.kernel.h() * m.kernel.h();
    parallel_for(nown, [&](index_t a) {
      T sum = T(0);
      m.water_water.for_each(a, [&](const auto& pr) {
        const index_t b = pr.j;
        const auto& xab = pr.xij;
        if (b == a) return;
        T psi = T(2) * (rt[a] - rt[b]);
        if (form == DiffusionForm::antuono) psi -= (grad[a] + grad[b]).dot(xab);
        sum += m.water_volume[b] * psi * xab.dot(pr.grad()) / (xab.squaredNorm() + eps2);
      });
      m.water_drho[a] += nw[a] * coef * sum;
    });
  }

  /// The density measure that is exactly linear in depth at hydrostatic rest. At rest
  /// dp = ρ̃ g dz, so the enthalpy ∫dp/ρ̃ = g z; for Tait water (exponent γ) it is
  /// c_f²/(γ − 1)·((ρ̃/ρ̃₀)^{γ−1} − 1), and ρ̃₀/c_f² times it,
  ///   q(ρ̃) = ρ̃₀/(γ − 1)·((ρ̃/ρ̃₀)^{γ−1} − 1) = ρ̃ − ρ̃₀ + O((ρ̃ − ρ̃₀)²/ρ̃₀),
  /// rises by exactly ρ̃₀ g z/c_f² = −∇ρ̃_H·Δx. Diffusing ρ̃ itself instead left the curvature
  /// of the Tait profile ((ρ̃/ρ̃₀)⁶ = 1 + 6 g z/c_f², 2.7e-4 relative at 10 m for c_f = 97.5
  /// m/s) to the diffusion, which drained the deep pressure (about −40 Pa/s in the interior
  /// and −200 Pa/s at the bottom row of the 10 m layer). An equation of state without a Tait
  /// exponent gets the linear form ρ̃ − ρ̃₀. Used only with gravity: without it the rest state
  /// is uniform, and ρ̃ itself is diffused as before.
  template <class Eos>
  static typename Eos::scalar_type rest_linear(const Eos& eos, typename Eos::scalar_type rho) {
    using T = typename Eos::scalar_type;
    const T rho0 = eos.reference_density();
    if constexpr (requires { Eos::exponent; }) {
      constexpr int e = Eos::exponent - 1;
      T r = rho / rho0, rp = T(1);
      for (int k = 0; k < e; ++k) rp *= r;
      return rho0 / T(e) * (rp - T(1));
    } else {
      return rho - rho0;
    }
  }
};

/// Elastic effective-stress rate from the constitutive law (eq. 21–22 with Jaumann rotation).
struct EffectiveStressRate {
  static constexpr const char* name = "effective stress rate";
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
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      m.soil_soil.for_each(i, [&](const auto& pr) { acc.noalias() += ms[pr.j] * (sl[i] + sl[pr.j]) * pr.grad(); });
      m.soil_acc[i] += acc;
    });
  }
};

namespace detail {
/// Monaghan's Π_ij (eq. 17–19) for an approaching pair, from v_ij·x_ij < 0 and r² = |x_ij|².
template <class T>
T monaghan_viscosity(T vx, T r2, T h, T c, T rho_mean, T alpha, T beta) {
  const T phi = h * vx / (r2 + T(0.01) * h * h);
  return (-alpha * c * phi + beta * phi * phi) / rho_mean;
}
}  // namespace detail

/// Monaghan artificial viscosity (eq. 17–19) within one phase: dv/dt += −Σ m_j Π_ij ∇_i W_ij,
/// with the pair's sound speed c_ij = ½(c_i + c_j) and density ½(ρ_i + ρ_j). `soil` selects the
/// phase. Sound speeds: √(M/ρ_s) for the skeleton (per particle, once per evaluation: the square
/// root per approaching pair was a third of the term's time), c_f for water.
struct ArtificialViscosity {
  static constexpr const char* name = "artificial viscosity";
  bool soil = true;
  double alpha = 0.1;
  double beta = 1.0;

  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    if (soil) {
      const T modulus = m.soil_law.p_wave_modulus();
      const auto& rho = m.soil.template get<field::Density>();
      auto& c = m.scratch.scalar_a;
      c.resize(m.soil.size());
      parallel_for(
          m.soil.size(), [&](index_t i) { c[i] = std::sqrt(modulus / rho[i]); }, kParallelMinCheap);
      apply(m, m.soil, m.soil_soil, m.soil_acc, [&c](index_t i, index_t j) { return T(0.5) * (c[i] + c[j]); });
    } else {
      const T c = m.water_eos.sound_speed();
      apply(m, m.water, m.water_water, m.water_acc, [c](index_t, index_t) { return c; });
    }
  }

 private:
  template <class M, class Set, class Pairs, class Acc, class Speed>
  void apply(M& m, const Set& set, const Pairs& pairs, Acc& out, Speed speed) const {
    using T = typename M::scalar_type;
    const auto& v = set.template get<field::Velocity>();
    const auto& mass = set.template get<field::Mass>();
    const auto& rho = set.template get<field::Density>();
    const T h = m.kernel.h();
    parallel_for(set.owned_size(), [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      pairs.for_each(i, [&](const auto& pr) {
        const index_t j = pr.j;
        if (j == i) return;
        const typename M::vec vij = v[i] - v[j];
        const T vx = vij.dot(pr.xij);
        // Separating pairs have Π = 0 and are skipped.
        if (vx >= T(0)) return;
        const T rho_mean = T(0.5) * (rho[i] + rho[j]);
        const T pi =
            detail::monaghan_viscosity(vx, pr.xij.squaredNorm(), h, speed(i, j), rho_mean, T(alpha), T(beta));
        acc -= (mass[j] * pi * pr.f) * pr.xij;
      });
      out[i] += acc;
    });
  }
};

/// The paper's viscosity of the skeleton (α_Π, β_Π = 0.1, 1.0) and of the water (0.01, 1.0),
/// as distinct types so that both can sit in one stepping policy.
struct SoilArtificialViscosity : ArtificialViscosity {
  static constexpr const char* name = "soil artificial viscosity";
  SoilArtificialViscosity() : ArtificialViscosity{true, 0.1, 1.0} {}
};
struct WaterArtificialViscosity : ArtificialViscosity {
  static constexpr const char* name = "water artificial viscosity";
  WaterArtificialViscosity() : ArtificialViscosity{false, 0.01, 1.0} {}
};

/// How WaterPressureGradient discretises ∇p: the symmetric sum form (pairwise antisymmetric:
/// momentum is conserved exactly, and missing neighbours act as p = 0 at a free surface) or
/// the difference form (no force from a uniform pressure; needs ghosts wherever the water
/// has a surface).
enum class PressureGradientForm { sum, difference };

/// Water pressure gradient (= −∇p/ρ_f, apparent density ρ_f), in one of two forms:
///   sum:        dv_a/dt += −Σ_b m_b (p_a/ρ_a² + p_b/ρ_b²) ∇̃_a W_ab,  ∇̃ with ½(L_a + L_b);
///   difference: dv_a/dt += −(1/ρ_a) L_a Σ_b V_b (p_b − p_a) ∇_a W_ab.
/// Both are exact for a linear pressure on a complete support. PorePressureCoupling gives the
/// water back the reaction +(1 − n)∇p of the skeleton's −(1 − n)∇p, so the water feels −n∇p
/// (eq. 8: −∇(np) + p∇n = −n∇p) and the mixture −∇p.
///
/// Why two. The sum form exerts a force on a particle in a uniform pressure p₀, −(2p₀/ρ_a)
/// Σ_b V_b ∇̃W_ab, which vanishes on a regular lattice but not off it: a pairwise repulsion
/// that holds the lattice under compression, and a compressed lattice buckles. Its shear modes
/// (rows or columns sliding alternately, displacement ⊥ wave vector, k = π/Δd) have a negative
/// stiffness of about 0.2 p₀/(ρ_f Δd²) on a square lattice at h = 1.2 Δd (the same with L_a,
/// ½(L_a + L_b) or the Bonet–Lok L_a, L_b weighting), and water has no shear stiffness to hold
/// it. In the mixture the drag overdamps the mode, which then grows at ≈ 0.2 p₀/(ρ_f Δd² β),
/// β = n g/k: in the 10 m layer at Δd = 0.25 m (p₀ ≈ 90 kPa, k = 0.01 m/s) about 2 /s, single
/// deep water particles drifting through the skeleton until they wrecked the deep pressure after
/// ~5 s. The difference form has no such force (a uniform pressure exerts none, in any
/// configuration) and is stable there; it is not pairwise antisymmetric, so total momentum is
/// conserved only to the discretisation error of ∮p dA, and it does not see a free surface (a
/// missing neighbour is not p = 0): use it where every water surface is a ghost wall or a
/// drained plate (whose −p ghosts make p pass through zero). The default is the sum form.
struct WaterPressureGradient {
  static constexpr const char* name = "water pressure gradient";
  PressureGradientForm form = PressureGradientForm::sum;

  template <class M>
  void accumulate(M& m) const {
    if (form == PressureGradientForm::difference) {
      difference_form(m);
      return;
    }
    using T = typename M::scalar_type;
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const auto& p = m.water.template get<field::Pressure>();
    // p/ρ² once per particle (owned and halo) rather than once per pair: the same bits.
    auto& pr2 = m.scratch.scalar_a;
    pr2.resize(m.water.size());
    parallel_for(
        m.water.size(), [&](index_t b) { pr2[b] = p[b] / (rho[b] * rho[b]); }, kParallelMinCheap);
    parallel_for(m.water.owned_size(), [&](index_t a) {
      const T pa = pr2[a];
      const auto& la = m.water_correction[a];
      typename M::vec acc = M::vec::Zero();
      m.water_water.for_each(a, [&](const auto& pr) {
        const index_t b = pr.j;
        const typename M::vec g = T(0.5) * (la + m.water_correction[b]) * pr.grad();
        acc -= mass[b] * (pa + pr2[b]) * g;
      });
      m.water_acc[a] += acc;
    });
  }

 private:
  template <class M>
  void difference_form(M& m) const {
    const auto& rho = m.water.template get<field::Density>();
    const auto& p = m.water.template get<field::Pressure>();
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec sum = M::vec::Zero();
      m.water_water.for_each(a, [&](const auto& pr) { sum += m.water_volume[pr.j] * (p[pr.j] - p[a]) * pr.grad(); });
      m.water_acc[a] -= m.water_correction[a] * sum / rho[a];
    });
  }
};

/// Monaghan's artificial pressure (eq. 20) against the tensile instability of the water:
/// dv_a/dt += −Σ_b m_b f_ab^ϑ (R_a + R_b) ∇_a W_ab, f_ab = W_ab / W(Δd), ϑ = W(0)/W(Δd),
/// R = ε|p|/ρ² where p < 0, else 0.
struct WaterArtificialPressure {
  static constexpr const char* name = "water artificial pressure";
  double epsilon = 0.2;
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const auto& p = m.water.template get<field::Pressure>();
    const T wdd = m.kernel.value(m.params.spacing);
    const T expo = m.kernel.value(T(0)) / wdd;
    // A ghost carries its source's correction: through a drained wall its pressure is −p by
    // construction (the p = 0 condition), not a tension of the water.
    const index_t nown = m.water.owned_size();
    auto rfac = [&](index_t b) {
      const index_t a = b < nown ? b : m.water_halo.source[b - nown];
      return p[a] < T(0) ? T(epsilon) * -p[a] / (rho[a] * rho[a]) : T(0);
    };
    parallel_for(m.water.owned_size(), [&](index_t a) {
      const T ra = rfac(a);
      typename M::vec acc = M::vec::Zero();
      m.water_water.for_each(a, [&](const auto& pr) {
        const index_t b = pr.j;
        const T rs = ra + rfac(b);
        if (rs == T(0) || b == a) return;
        acc -= mass[b] * std::pow(pr.w / wdd, expo) * rs * pr.grad();
      });
      m.water_acc[a] += acc;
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
      Eigen::SelfAdjointEigenSolver<Mat<D, T>> es(si);
      Vec<D, T> rp = Vec<D, T>::Zero();
      for (int k = 0; k < D; ++k) {
        if (es.eigenvalues()[k] > T(0)) rp[k] = -T(epsilon) * es.eigenvalues()[k] / (rho[i] * rho[i]);
      }
      rt[i] = es.eigenvectors() * rp.asDiagonal() * es.eigenvectors().transpose();
      active[i] = rp.squaredNorm() > T(0);
    });
    if (std::find(active.begin(), active.end(), char(1)) == active.end()) return;
    const T wdd = m.kernel.value(m.params.spacing);
    const T expo = m.kernel.value(T(0)) / wdd;
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      m.soil_soil.for_each(i, [&](const auto& pr) {
        const index_t j = pr.j;
        if (j == i || !(active[i] || active[j])) return;
        T fn;
        if (form == ArtificialStressForm::paper) {
          fn = std::pow(pr.w / wdd, expo);
        } else {
          if (!(pr.w > wdd)) return;  // r ≥ Δd (W decreases with r)
          fn = std::pow(pr.w / wdd, expo) - T(1);
        }
        acc += mass[j] * fn * (rt[i] + rt[j]) * pr.grad();
      });
      m.soil_acc[i] += acc;
    });
  }
};

/// Pore-pressure interaction between the phases as one soil–water pair force,
///   F_{i←a} = −(1 − n_i) V_i V_a (p_a − p̄_i) C_i ∇_i W_ia,  F_{a←i} = −F_{i←a},
/// with the soil's cross-phase correction C_i (Mixture::soil_cross_correction) and p̄_i the water
/// pressure at soil particle i from a first-order (kernel-weighted least-squares) fit of its
/// water neighbours. Summed at a soil particle it is −(1 − n)∇p (eq. 14, second term); summed
/// at a water particle it is the local reaction +(1 − n)∇p, so that with
/// WaterPressureGradient's −∇p the water feels −n∇p, as eq. 8's −∇(np) + p∇n does. Both are
/// exact for a linear pressure wherever the lattices are uniform, whatever their offset (C_a
/// then equals C_i; the own-phase L did not: the flux of a seeping column fell as the water
/// moved through the skeleton). C_i alone rather than ½(C_i + C_a): the soil side stays exact
/// where the water's soil support is truncated (a free drained side, the soil's edge), where
/// C_a is far from C_i and the average misjudged the soil's force (Mandel's undrained
/// pressure 5.3 % of p₀ off instead of 4.0 %). The pair is each other's reaction: momentum is
/// conserved exactly.
struct PorePressureCoupling {
  static constexpr const char* name = "pore pressure coupling";
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    using vec = typename M::vec;
    using mat = typename M::mat;
    const auto& ns = m.soil.template get<field::Porosity>();
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const auto& p = m.water.template get<field::Pressure>();
    // Water pressure at the soil particles, so that the pair force is written in difference
    // form, p_a − p̄_i: it then vanishes exactly for a uniform pressure whatever the offset
    // between the two lattices. (Without it, Σ_a V_a ∇W_ia — the gradient of the water's
    // kernel sum at i, which oscillates with the relative offset of the phases — times p acts
    // as a spurious interphase force of order p·0.1/Δd, growing with resolution.) First order,
    // p̄_i = p̂ − ĝ·r̂ (weights V_a W_ia; r = x_a − x_i, r̂ and p̂ their weighted means, ĝ the
    // weighted least-squares gradient), so that p_a − p̄_i is ∇p·(x_a − x_i) for a linear p:
    // a Shepard p̄_i is off by ∇p·r̂, which is not zero once the lattices are offset and which
    // the corrected gradient turns into a force. Shepard where the neighbours do not span the
    // space (nearly collinear or too few).
    const index_t ns_owned = m.soil.owned_size();
    const T rho0 = m.water_eos.reference_density();
    std::vector<T>& pbar = pbar_;
    pbar.assign(ns_owned, T(0));
    // The fitted gradient, for soil ghosts through planes the water does not see (below);
    // hydrostatic where there is no fit.
    auto& gbar = m.scratch.vec_a;
    gbar.assign(ns_owned, vec(rho0 * m.params.gravity));
    // The cross-phase correction C_i (Mixture::soil_cross_correction) comes out of the same
    // pass over i's water neighbours: its moment Σ_a V_a ∇_i W_ia ⊗ (x_a − x_i) = −Σ_a V_a f_ia
    // x_ia ⊗ x_ia is the fit's second moment with the weight f instead of W.
    m.soil_cross_correction.resize(ns_owned);
    parallel_for(ns_owned, [&](index_t i) {
      T wsum = T(0), psum = T(0);
      vec rsum = vec::Zero(), prsum = vec::Zero();
      mat rrsum = mat::Zero(), moment = mat::Zero();
      m.soil_water.for_each(i, [&](const auto& pr) {
        const T va = m.water_volume[pr.j];
        const T w = va * pr.w;
        const T wp = w * p[pr.j];
        const mat xx = pr.xij * pr.xij.transpose();
        wsum += w;
        psum += wp;
        rsum.noalias() -= w * pr.xij;
        prsum.noalias() -= wp * pr.xij;
        rrsum.noalias() += w * xx;
        moment.noalias() -= (va * pr.f) * xx;
      });
      m.soil_cross_correction[i] = M::correction_from_moment(moment);
      if (wsum <= T(0)) return;
      const T pm = psum / wsum;
      const vec rm = rsum / wsum;
      const mat cov = rrsum / wsum - rm * rm.transpose();
      const T scale = cov.trace() / T(M::dim);
      if (!(scale > T(0)) || cov.determinant() <= T(1e-3) * std::pow(scale, M::dim)) {
        pbar[i] = pm;
        return;
      }
      gbar[i] = cov.inverse() * (prsum / wsum - pm * rm);
      pbar[i] = pm - gbar[i].dot(rm);
    });
    // Soil ghosts see the water ghosts' pressure field: the same hydrostatic extrapolation,
    // and a sign change through each drained (permeable) wall. Through a plane that mirrors
    // the soil only (no water ghost carries its bit: the water there is real and flows
    // through, e.g. a screen over a reservoir), the pressure continues linearly with the
    // source's fitted gradient instead: a hydrostatic shift there leaves out the seepage
    // gradient, γ_w i per unit length, and the water next to the plane is pushed by it.
    const auto& xs = m.soil.template get<field::Position>();
    unsigned water_planes = 0;
    for (const unsigned bits : m.water_halo.planes) water_planes |= bits;
    pbar.resize(m.soil.size());
    for (std::size_t k = 0; k < m.soil_halo.source.size(); ++k) {
      const index_t g = ns_owned + k;
      const index_t src = m.soil_halo.source[k];
      const int flips = std::popcount(m.soil_halo.planes[k] & m.permeable_planes);
      // Periodic images (no wall plane) are the same water: no extrapolation. Through a
      // drained wall the water ghosts take −p (no hydrostatic shift), so the same here.
      // The shift is MirrorWalls::hydrostatic_extrapolation's: dp = ρ̃(p) g·dx by the midpoint
      // rule, with the compressed water's density (ρ̃₀ made it 1 % short at 10 m depth).
      const bool shifted = m.soil_halo.planes[k] != 0 && flips == 0;
      const bool soil_only = (m.soil_halo.planes[k] & ~water_planes) != 0u;
      T base = pbar[src];
      if (shifted && soil_only) {
        base += gbar[src].dot(xs[g] - xs[src]);
      } else if (shifted) {
        const T gdx = m.params.gravity.dot(xs[g] - xs[src]);
        base += m.water_eos.density(base + T(0.5) * m.water_eos.density(base) * gdx) * gdx;
      }
      pbar[g] = (flips % 2 == 0) ? base : -base;
    }
    // Pair force on soil i from water a, written once and used from both sides.
    // ∇_i W_ia from the soil side is −∇_a W_ai from the water side, exactly (negation).
    M::extend_to_halo(m.soil_cross_correction, ns_owned, m.soil_halo);
    auto pair = [&](index_t i, index_t a, const typename M::vec& grad_ia) {
      const vec g = m.soil_cross_correction[i] * grad_ia;
      return vec(-(T(1) - ns[i]) * m.soil_volume[i] * m.water_volume[a] * (p[a] - pbar[i]) * g);
    };
    // The soil side sums the same pair forces with C_i and the soil factors taken out of the
    // sum (one matrix product per particle instead of per pair); it differs from Σ pair(i, a)
    // by rounding only, so the exchange is antisymmetric to round-off.
    parallel_for(ns_owned, [&](index_t i) {
      typename M::vec f = M::vec::Zero();
      const T pi = pbar[i];
      m.soil_water.for_each(i, [&](const auto& pr) { f += (m.water_volume[pr.j] * (p[pr.j] - pi) * pr.f) * pr.xij; });
      m.soil_acc[i] -= ((T(1) - ns[i]) * m.soil_volume[i] / ms[i]) * (m.soil_cross_correction[i] * f);
    });
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec f = M::vec::Zero();
      m.water_soil.for_each(a, [&](const auto& pr) { f -= pair(pr.j, a, typename M::vec(-pr.grad())); });
      m.water_acc[a] += f / mw[a];
    });
    // Water ghosts made through a plane that makes no soil ghost (a drained free surface of
    // the skeleton, where only the water is mirrored: Mandel's side, the step load's top) are
    // not material: the pair force a soil particle takes from one is half of an interphase
    // exchange whose other half was lost with the ghost, a net force on the mixture. Its
    // reaction goes to the ghost's source, so that the exchange stays internal and the mixture
    // feels −∇p from the water pressure term alone. Measured in Mandel's problem (Δd = 0.25 m,
    // at the end of the 0.75 s ramp): the lost reactions pulled the strip outward by 0.036 p₀b
    // at k = 2e-3 m/s and, in the undrained limit (k = 2e-7), by 0.23 / 0.29 / 0.42 p₀b at
    // CFL 0.4 / 0.25 / 0.1 (with the pressure of the water next to the side), a tensile total
    // σ_xx of that size in the interior instead of 0 and a centre pressure 12–20 % of p₀ low,
    // lower the smaller Δt; with the reaction kept, the undrained centre is 4.3–4.9 % low at
    // all three (the rest is the soil's artificial stress at the free side) and the net
    // interphase force over the strip ≤ 15 N/m instead of 570–1050. Through planes that mirror
    // both phases the soil and water ghosts' pairs balance and are left alone. Serial (a
    // scatter onto the sources), and only when such ghosts exist.
    unsigned soil_planes = 0;
    for (const unsigned bits : m.soil_halo.planes) soil_planes |= bits;
    const index_t nw_owned = m.water.owned_size();
    bool water_only = false;
    for (const unsigned bits : m.water_halo.planes) water_only = water_only || (bits & ~soil_planes) != 0u;
    if (water_only) {
      for (index_t i = 0; i < ns_owned; ++i) {
        m.soil_water.for_each(i, [&](const auto& pr) {
          const index_t g = pr.j;
          if (g < nw_owned || !(m.water_halo.planes[g - nw_owned] & ~soil_planes)) return;
          const index_t src = m.water_halo.source[g - nw_owned];
          m.water_acc[src] -= pair(i, g, typename M::vec(pr.grad())) / mw[src];
        });
      }
    }
  }

 private:
  mutable std::vector<double> pbar_;  // scratch of the current evaluation
};

/// Explicit or implicit treatment of the Darcy drag.
enum class DragIntegration { explicit_, implicit };

/// Darcy drag (eq. 9, 14–16) between soil i and water a as a pair force
///   F_{i←a} = c_ia (v_a − v_i),  c_ia = V_i V_a n_a² γ_w / k · W_ia · 2/(S_i + S_a),
/// with S_i = Σ_a V_a W_ia and S_a = Σ_i V_i W_ai the kernel sums of the other phase: the
/// symmetric normalisation keeps the pair exchange equal and opposite and makes the drag
/// exact (per unit volume n²γ_w w/k) also where the support is truncated. Halo copies do not
/// take part (the drag is local, and the normalisation accounts for what is missing).
///
/// Explicit: adds the forces to the accelerations; stable for Δt < 2/β,
/// β = (n g/k)(1 + n ρ̃_f/((1 − n) ρ̃_s)). Implicit: after the explicit kick, each pair's
/// impulse J_ia = c_ia Δt (v_a* − v_i*)/(1 + Δt (C_i/m_i + C_a/m_a)), C the particle's total
/// coefficient, is exchanged; for a uniform flow this is backward Euler on the relative
/// velocity, stable for any Δt, and it reproduces Darcy's steady state exactly.
struct DarcyDrag {
  static constexpr const char* name = "Darcy drag";
  DragIntegration integration = DragIntegration::implicit;

  explicit DarcyDrag(DragIntegration how = DragIntegration::implicit) : integration(how) {}

  template <class M>
  void accumulate(M& m) const {
    coefficients(m);
    if (integration != DragIntegration::explicit_) return;
    const auto& vs = m.soil.template get<field::Velocity>();
    const auto& vw = m.water.template get<field::Velocity>();
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    parallel_for(m.soil.owned_size(), [&](index_t i) {
      typename M::vec f = M::vec::Zero();
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const index_t a = m.soil_water[k].j;
        if (a < m.water.owned_size()) f += c_soil_[k] * (vw[a] - vs[i]);
      }
      m.soil_acc[i] += f / ms[i];
    });
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec f = M::vec::Zero();
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const index_t i = m.water_soil[k].j;
        if (i < m.soil.owned_size()) f += c_water_[k] * (vs[i] - vw[a]);
      }
      m.water_acc[a] += f / mw[a];
    });
  }

  template <class M>
  void implicit_update(M& m, typename M::scalar_type dt, std::vector<typename M::vec>& vs,
                       std::vector<typename M::vec>& vw) const {
    if (integration != DragIntegration::implicit) return;
    using vec = typename M::vec;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    impulse_factors(m, dt);
    // Gather both sides from the velocities before the update, then apply. The pair's impulse
    // g_ia (v_a − v_i) has the same bits from both lists (g is), so momentum is exact.
    auto& dv_soil = m.scratch.vec_a;
    auto& dv_water = m.scratch.vec_b;
    dv_soil.resize(ns);
    dv_water.resize(na);
    parallel_for(ns, [&](index_t i) {
      vec sum = vec::Zero();
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const std::uint32_t a = j_soil_[k];
        if (a != kNotOwned) sum += g_soil_[k] * (vw[a] - vs[i]);
      }
      // A held skeleton is infinitely heavy: 1/m_i = 0.
      dv_soil[i] = m.soil_held ? vec::Zero().eval() : vec(sum / ms[i]);
    });
    parallel_for(na, [&](index_t a) {
      vec sum = vec::Zero();
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const std::uint32_t i = j_water_[k];
        if (i != kNotOwned) sum += g_water_[k] * (vw[a] - vs[i]);
      }
      dv_water[a] = -sum / mw[a];
    });
    parallel_for(
        ns, [&](index_t i) { vs[i] += dv_soil[i]; }, kParallelMinCheap);
    parallel_for(
        na, [&](index_t a) { vw[a] += dv_water[a]; }, kParallelMinCheap);
  }

  /// Explicit stability limit 2/β (infinite for the implicit treatment).
  template <class M>
  typename M::scalar_type time_step_limit(const M& m) const {
    using T = typename M::scalar_type;
    if (integration == DragIntegration::implicit) return std::numeric_limits<T>::infinity();
    const auto& ns = m.soil.template get<field::Porosity>();
    T nmax = T(0);
    for (index_t i = 0; i < m.soil.owned_size(); ++i) nmax = std::max(nmax, ns[i]);
    const T rho_f = m.water_eos.reference_density();
    const T beta = nmax * m.params.gravity_for_darcy / m.params.conductivity *
                   (T(1) + nmax * rho_f / ((T(1) - nmax) * m.params.soil_grain_density));
    return T(2) / beta;
  }

 private:
  // Kernel sums S, the pair coefficients c_ia (cached per pair of both lists, computed by the
  // same expression from both sides) and the particles' totals C.
  template <class M>
  void coefficients(M& m) const {
    using T = typename M::scalar_type;
    const auto& nw = m.water.template get<field::Porosity>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    // Every entry read later is written first (the loops below, and c_ only where the other
    // particle is owned, which is also the only place it is read): no zero fill.
    sum_s_.resize(ns);
    sum_w_.resize(na);
    parallel_for(ns, [&](index_t i) {
      T s = T(0);
      m.soil_water.for_each(i, [&](const auto& pr) {
        if (pr.j < na) s += m.water_volume[pr.j] * pr.w;
      });
      sum_s_[i] = s;
    });
    parallel_for(na, [&](index_t a) {
      T s = T(0);
      m.water_soil.for_each(a, [&](const auto& pr) {
        if (pr.j < ns) s += m.soil_volume[pr.j] * pr.w;
      });
      sum_w_[a] = s;
    });
    const T gw = m.water_eos.reference_density() * m.params.gravity_for_darcy / m.params.conductivity;
    // The water particle's factor 2 γ_w/k · V_a n_a² once per particle; the pair then costs one
    // multiply chain and one division, by the same expression from both lists (the same bits).
    auto& fw = m.scratch.scalar_a;
    fw.resize(na);
    parallel_for(
        na, [&](index_t a) { fw[a] = T(2) * gw * m.water_volume[a] * nw[a] * nw[a]; }, kParallelMinCheap);
    auto coef = [&](index_t i, index_t a, T w) { return m.soil_volume[i] * fw[a] * w / (sum_s_[i] + sum_w_[a]); };
    factors_valid_ = false;
    c_soil_.resize(m.soil_water.size());
    c_water_.resize(m.water_soil.size());
    total_s_.resize(ns);
    total_w_.resize(na);
    parallel_for(ns, [&](index_t i) {
      T total = T(0);
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const auto& pr = m.soil_water[k];
        if (pr.j < na) total += (c_soil_[k] = coef(i, pr.j, pr.w));
      }
      total_s_[i] = total;
    });
    parallel_for(na, [&](index_t a) {
      T total = T(0);
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const auto& pr = m.water_soil[k];
        if (pr.j < ns) total += (c_water_[k] = coef(pr.j, a, pr.w));
      }
      total_w_[a] = total;
    });
  }

  // The pairwise implicit update over dt: the pair's relative velocity w relaxes by
  // w ← w/(1 + dt (C_i/m_i + C_a/m_a)), i.e. the impulse on the soil particle is
  // g_ia (v_a − v_i) with g_ia = c_ia dt/(1 + dt (C_i/m_i + C_a/m_a)). g depends on the
  // coefficients and dt only, so the two or three updates a step makes with the same
  // coefficients and dt (velocity Verlet: the second kick, the next step's first kick and its
  // prediction) share one computation of it and need no division per pair.
  template <class M>
  void impulse_factors(M& m, typename M::scalar_type dt) const {
    using T = typename M::scalar_type;
    if (factors_valid_ && factors_dt_ == double(dt) && factors_held_ == m.soil_held) return;
    const auto& ms = m.soil.template get<field::Mass>();
    const auto& mw = m.water.template get<field::Mass>();
    const index_t ns = m.soil.owned_size();
    const index_t na = m.water.owned_size();
    if (ns >= kNotOwned || na >= kNotOwned)
      throw std::length_error("sphmix: DarcyDrag: the implicit update indexes particles with 32 bits; " +
                              std::to_string(ns) + " soil and " + std::to_string(na) + " water particles");
    rate_s_.resize(ns);
    rate_w_.resize(na);
    // C_i/m_i and C_a/m_a once per particle; a held skeleton is infinitely heavy (1/m_i = 0).
    parallel_for(
        ns, [&](index_t i) { rate_s_[i] = m.soil_held ? T(0) : total_s_[i] / ms[i]; }, kParallelMinCheap);
    parallel_for(
        na, [&](index_t a) { rate_w_[a] = total_w_[a] / mw[a]; }, kParallelMinCheap);
    auto factor = [&](index_t i, index_t a, T c) { return c * dt / (T(1) + dt * (rate_s_[i] + rate_w_[a])); };
    g_soil_.resize(c_soil_.size());
    g_water_.resize(c_water_.size());
    j_soil_.resize(c_soil_.size());
    j_water_.resize(c_water_.size());
    parallel_for(ns, [&](index_t i) {
      for (index_t k = m.soil_water.begin(i); k < m.soil_water.end(i); ++k) {
        const index_t a = m.soil_water[k].j;
        j_soil_[k] = a < na ? std::uint32_t(a) : kNotOwned;
        if (a < na) g_soil_[k] = factor(i, a, c_soil_[k]);
      }
    });
    parallel_for(na, [&](index_t a) {
      for (index_t k = m.water_soil.begin(a); k < m.water_soil.end(a); ++k) {
        const index_t i = m.water_soil[k].j;
        j_water_[k] = i < ns ? std::uint32_t(i) : kNotOwned;
        if (i < ns) g_water_[k] = factor(i, a, c_water_[k]);
      }
    });
    factors_valid_ = true;
    factors_dt_ = double(dt);
    factors_held_ = m.soil_held;
  }

  // Workspace of the current evaluation (mutable: a term is a value policy, this is scratch).
  // The impulse factors g are valid for the coefficients of the last evaluation, factors_dt_
  // and factors_held_.
  mutable std::vector<double> sum_s_, sum_w_, total_s_, total_w_, c_soil_, c_water_, rate_s_, rate_w_, g_soil_,
      g_water_;
  // The neighbour indices of the pairs again, as 4 bytes each (kNotOwned for halo
  // neighbours): the implicit update runs three times per velocity Verlet step and streams only
  // these and g, not the 40-byte pairs.
  static constexpr std::uint32_t kNotOwned = 0xffffffffu;
  mutable std::vector<std::uint32_t> j_soil_, j_water_;
  mutable bool factors_valid_ = false;
  mutable double factors_dt_ = 0.0;
  mutable bool factors_held_ = false;
};

/// Newtonian viscous stress of the water (eq. 24–25), τ = μ_f (L + Lᵀ − ⅔ tr L I), and its
/// divergence ∇·(nτ) in the symmetric form Σ_b m_b (n_a τ_a/ρ_a² + n_b τ_b/ρ_b²) · ∇_a W_ab.
/// Halo copies take the τ of the particle they image.
struct WaterViscousStress {
  static constexpr const char* name = "water viscous stress";
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    constexpr int D = M::dim;
    using mat = Mat<D, T>;
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const auto& n = m.water.template get<field::Porosity>();
    const T mu = m.params.water_viscosity;
    // L = ∇v_a is Mixture::update_kinematics' (the same corrected sum, computed once there).
    auto& tau = m.scratch.mat_a;
    tau.resize(m.water.owned_size());
    parallel_for(m.water.owned_size(), [&](index_t a) {
      const mat& l = m.water_vel_grad[a];
      tau[a] = mu * (l + l.transpose() - (T(2) / T(3)) * l.trace() * mat::Identity()) * n[a] / (rho[a] * rho[a]);
    });
    M::extend_to_halo(tau, m.water.owned_size(), m.water_halo);
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec acc = M::vec::Zero();
      m.water_water.for_each(a, [&](const auto& pr) {
        const index_t b = pr.j;
        acc.noalias() += mass[b] * (tau[a] + tau[b]) * pr.grad();
      });
      m.water_acc[a] += acc;
    });
  }

  /// Viscous diffusion limit 0.125 h² ρ̃_f / μ_f.
  template <class M>
  typename M::scalar_type time_step_limit(const M& m) const {
    using T = typename M::scalar_type;
    return T(0.125) * m.kernel.h() * m.kernel.h() * m.water_eos.reference_density() / m.params.water_viscosity;
  }
};

/// Body force: dv/dt += g for both phases.
struct Gravity {
  static constexpr const char* name = "gravity";
  template <class M>
  void accumulate(M& m) const {
    const auto g = m.params.gravity;
    parallel_for(
        m.soil_acc.size(), [&](index_t i) { m.soil_acc[i] += g; }, kParallelMinCheap);
    parallel_for(
        m.water_acc.size(), [&](index_t a) { m.water_acc[a] += g; }, kParallelMinCheap);
  }
};

}  // namespace terms
}  // namespace sphmix
