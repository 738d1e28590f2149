#pragma once
/// \file
/// The water's terms: pressure gradient, artificial pressure and Newtonian viscous stress.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/kernel/power_weight.hpp>
#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sphmix {
namespace terms {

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
  static constexpr TermHooks hooks = TermHooks::none;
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
    const auto& x = m.water.template get<field::Position>();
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
      m.water_water.for_each(a, x, x, [&](const auto& pr) {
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
    const auto& x = m.water.template get<field::Position>();
    const auto& p = m.water.template get<field::Pressure>();
    parallel_for(m.water.owned_size(), [&](index_t a) {
      typename M::vec sum = M::vec::Zero();
      m.water_water.for_each(a, x, x,
                             [&](const auto& pr) { sum += m.water_volume[pr.j] * (p[pr.j] - p[a]) * pr.grad(); });
      m.water_acc[a] -= m.water_correction[a] * sum / rho[a];
    });
  }
};

/// Monaghan's artificial pressure (eq. 20) against the tensile instability of the water:
/// dv_a/dt += −Σ_b m_b f_ab^ϑ (R_a + R_b) ∇_a W_ab, f_ab = W_ab / W(Δd), ϑ = W(0)/W(Δd),
/// R = ε|p|/ρ² where p < 0, else 0.
struct WaterArtificialPressure {
  static constexpr const char* name = "water artificial pressure";
  static constexpr TermHooks hooks = TermHooks::none;
  double epsilon = 0.2;
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const auto& x = m.water.template get<field::Position>();
    const auto& p = m.water.template get<field::Pressure>();
    // g = f^ϑ from the table (KernelPowerWeight): std::pow per pair was most of this term's cost.
    m.tensile_weight.prepare(m.kernel, m.params.spacing);
    const auto& weight = m.tensile_weight;
    // R once per particle (owned and halo) rather than for both ends of every pair: the same
    // bits. A ghost carries its source's R: through a drained wall its pressure is −p by
    // construction (the p = 0 condition), not a tension of the water.
    const index_t nown = m.water.owned_size();
    auto& rfac = m.scratch.scalar_a;
    rfac.resize(m.water.size());
    parallel_for(
        m.water.size(),
        [&](index_t b) {
          const index_t a = b < nown ? b : m.water_halo.source[b - nown];
          rfac[b] = p[a] < T(0) ? T(epsilon) * -p[a] / (rho[a] * rho[a]) : T(0);
        },
        kParallelMinCheap);
    // No water in tension (the usual state): no pair has a force.
    if (std::all_of(rfac.begin(), rfac.end(), [](T r) { return r == T(0); })) return;
    const auto& list = m.water_water;
    constexpr int chunk = KernelPowerWeight<T>::batch;
    parallel_for(m.water.owned_size(), [&](index_t a) {
      // Row a a chunk at a time: first the pairs with a force, gathered without a branch (a
      // branch per pair mispredicts where tension is patchy and on the pairs beyond the
      // support, a quarter of the list), then their squared distances, their weights in one
      // batch and the forces. The pairs left out add an exact zero in the pair sum (R_a + R_b
      // = 0, or ∇W = 0 beyond the support; a itself has x_aa = 0 and is kept), and skipping an
      // exact zero leaves a sum that starts at +0 unchanged (it can never become −0): the bits
      // are those of adding every pair.
      alignas(64) T v[chunk], fs[chunk], rs[chunk];
      index_t bs[chunk];
      const T ra = rfac[a];
      const typename M::vec xa = x[a];
      typename M::vec acc = M::vec::Zero();
      for (index_t k0 = list.begin(a), e = list.end(a); k0 < e; k0 += chunk) {
        const int len = int(std::min<index_t>(chunk, e - k0));
        int n = 0;
        list.prefetch(k0 + 4 * chunk, chunk);
        for (int c = 0; c < len; ++c) {
          const auto& pr = list[k0 + c];
          const T r = ra + rfac[pr.j];
          bs[n] = pr.j;
          fs[n] = pr.f;
          rs[n] = r;
          n += int(r != T(0)) & int(pr.f != T(0));
        }
        if (n == 0) continue;
        for (int c = 0; c < n; ++c) {
          const typename M::vec xab = xa - x[bs[c]];
          v[c] = xab.squaredNorm();
        }
        weight.evaluate(v, n);
        for (int c = 0; c < n; ++c) {
          const index_t b = bs[c];
          const typename M::vec grad = fs[c] * typename M::vec(xa - x[b]);
          acc -= mass[b] * v[c] * rs[c] * grad;
        }
      }
      m.water_acc[a] += acc;
    });
  }
};

/// Newtonian viscous stress of the water (eq. 24–25), τ = μ_f (L + Lᵀ − ⅔ tr L I), and its
/// divergence ∇·(nτ) in the symmetric form Σ_b m_b (n_a τ_a/ρ_a² + n_b τ_b/ρ_b²) · ∇_a W_ab.
/// Halo copies take the τ of the particle they image.
struct WaterViscousStress {
  static constexpr const char* name = "water viscous stress";
  static constexpr TermHooks hooks = TermHooks::time_step_limit;
  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    constexpr int D = M::dim;
    using mat = Mat<D, T>;
    const auto& mass = m.water.template get<field::Mass>();
    const auto& rho = m.water.template get<field::Density>();
    const auto& x = m.water.template get<field::Position>();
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
      m.water_water.for_each(a, x, x, [&](const auto& pr) {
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

}  // namespace terms
}  // namespace sphmix
