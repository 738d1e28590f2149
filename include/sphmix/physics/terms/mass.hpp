#pragma once
/// \file
/// Mass and porosity rates, and δ-SPH density diffusion on the water.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <cmath>

namespace sphmix {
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
  static constexpr TermHooks hooks = TermHooks::none;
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
  static constexpr TermHooks hooks = TermHooks::none;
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
        m.water_water.for_each(a, x, x, [&](const auto& pr) {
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
      m.water_water.for_each(a, x, x, [&](const auto& pr) {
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

}  // namespace terms
}  // namespace sphmix
