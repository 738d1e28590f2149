#pragma once
/// \file
/// Hourglass control of the skeleton: a viscosity that acts on the part of the velocity field
/// the corrected velocity gradient does not see.
/// Conventions (physics/terms.hpp): σ′ tension positive; i, j soil; V = m/ρ. Gather loop over
/// owned particles, halo particles as neighbours.
///
/// Why: the SPH gradient of a field that alternates from one particle row to the next is zero
/// (the two neighbours of a row, one on each side, cancel), so the velocity gradient that
/// drives the stress rate does not see such a velocity, and the stress divergence does not see
/// such a stress. Elastic soil seldom excites these zero-energy modes; plastic soil at its
/// limit does. Without this term a dry Drucker–Prager slope tilted towards its friction angle
/// of 30° at Δd = H/20 slides in alternate rows, ±8 mm/s, with the shear ratio τ/σ′
/// alternating by ±3 % about the row mean, and fails at 29.0° (at 29.9° with it, at H/10 as at
/// H/20 and H/40; docs/validation.md, "The infinite slope").
///
/// The term is Morris's viscous Laplacian applied to the pair's departure from the linear
/// field that the two particles' velocity gradients describe:
///   dv_i/dt += Σ_j m_j (2 ν_ij/ρ̄_ij) (x_ij · ∇_i W_ij)/(r_ij² + 0.01 h²) e_ij,
///   e_ij = v_ij − ½(L_i + L_j) x_ij,   ν_ij = ζ h c_ij,
/// with L the corrected velocity gradient (Mixture::update_kinematics), c_ij the pair's mean P
/// wave speed √(M/ρ), ρ̄_ij the pair's mean density. For a velocity field linear over the
/// support e_ij = 0 up to the gradient's own second-order error: homogeneous deformation,
/// rigid rotation and uniform plastic shear flow are not damped, a zigzag is damped at the
/// full Laplacian rate. e_ji = −e_ij and the weight is symmetric, so momentum is conserved
/// between owned particles. A halo neighbour that is a translated image (a PeriodicBox's, its
/// map the identity) takes its source's L; a wall's ghost is measured against L_i alone (its
/// velocity field is the wall's reflection of the source's, whose gradient the ghost does not
/// carry).
///
/// The default ζ = 0.05 is a compromise measured on two plastic cases (docs/validation.md,
/// "The infinite slope"). On the slope the threshold at H/20 is right from ζ = 0.005 on, but at
/// H/40 it needs ζ ≥ 0.05 (28.8° at 0.02, 29.9° at 0.05 and 0.1). The term is a viscosity and
/// so adds to the strength of a fast flow: Prandtl's footing at B/20, pushed at 0.05 m/s, reads
/// +3.9 % without it and +4.7 / +5.3 / +5.7 % at ζ = 0.02 / 0.05 / 0.1; pushed at 0.025 m/s,
/// +4.7 % at 0.05. ζ = 0 switches the term off. Explicit viscous stability asks
/// Δt ≤ 0.125 h²/ν, 2.5 h/c at ζ = 0.05, far above the P wave's CFL step.
#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphmix {
namespace terms {

/// See the file comment. `zeta` is the dimensionless viscosity ν/(h c).
struct SoilHourglassControl {
  static constexpr const char* name = "soil hourglass control";
  static constexpr TermHooks hooks = TermHooks::time_step_limit;
  double zeta = 0.05;

  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    constexpr int D = M::dim;
    if (!(zeta > 0)) return;
    const auto& v = m.soil.template get<field::Velocity>();
    const auto& mass = m.soil.template get<field::Mass>();
    const auto& rho = m.soil.template get<field::Density>();
    const auto& x = m.soil.template get<field::Position>();
    const index_t owned = m.soil.owned_size();
    const T h = m.kernel.h();
    const T eta2 = T(0.01) * h * h;
    const T modulus = m.soil_law.p_wave_modulus();
    // The P wave speed per particle (owned and halo), and the in-plane velocity gradient of the
    // owned particles and of the translated images (a wall's ghost uses L_i: see above).
    auto& c = m.scratch.scalar_a;
    c.resize(m.soil.size());
    parallel_for(
        m.soil.size(), [&](index_t i) { c[i] = std::sqrt(modulus / rho[i]); }, kParallelMinCheap);
    auto& grad = m.scratch.mat_a;
    grad.resize(m.soil.size());
    parallel_for(
        owned, [&](index_t i) { grad[i] = m.soil_vel_grad[i].template topLeftCorner<D, D>(); }, kParallelMinCheap);
    const auto& halo = m.soil_halo;
    for (std::size_t k = 0; k < halo.source.size(); ++k)
      if (halo.rotation[k].isIdentity()) grad[owned + index_t(k)] = grad[halo.source[k]];
    const T two_zeta_h = T(2) * T(zeta) * h;
    parallel_for(owned, [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      const Mat<D, T>& li = grad[i];
      m.soil_soil.for_each(i, x, x, [&](const auto& pr) {
        const index_t j = pr.j;
        if (j == i) return;
        const bool own_field = j < owned || halo.rotation[std::size_t(j - owned)].isIdentity();
        const Mat<D, T>& lj = own_field ? grad[j] : li;
        const typename M::vec e = (v[i] - v[j]) - T(0.5) * (li + lj) * pr.xij;
        const T r2 = pr.xij.squaredNorm();
        // x_ij · ∇W = f r² (pr.f = W'(r)/r < 0): the pair pulls v_i towards the linear field.
        const T nu2 = two_zeta_h * T(0.5) * (c[i] + c[j]);
        const T w = mass[j] * nu2 / (T(0.5) * (rho[i] + rho[j])) * pr.f * r2 / (r2 + eta2);
        acc.noalias() += w * e;
      });
      m.soil_acc[i] += acc;
    });
  }

  /// Explicit viscous stability, 0.125 h²/ν with the fastest P wave (the policy takes half).
  template <class M>
  typename M::scalar_type time_step_limit(const M& m) const {
    using T = typename M::scalar_type;
    if (!(zeta > 0) || m.soil.owned_size() == 0) return std::numeric_limits<T>::infinity();
    const auto& rho = m.soil.template get<field::Density>();
    T rho_min = std::numeric_limits<T>::infinity();
    for (index_t i = 0; i < m.soil.owned_size(); ++i) rho_min = std::min(rho_min, rho[i]);
    const T c = std::sqrt(m.soil_law.p_wave_modulus() / rho_min);
    return T(0.125) * m.kernel.h() / (T(zeta) * c);
  }
};

}  // namespace terms
}  // namespace sphmix
