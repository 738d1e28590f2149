#pragma once
/// \file
/// Monaghan artificial viscosity within one phase, and the paper's soil and water variants.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

#include <cmath>

namespace sphmix {
namespace terms {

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
  static constexpr TermHooks hooks = TermHooks::none;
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
    const auto& x = set.template get<field::Position>();
    const T h = m.kernel.h();
    parallel_for(set.owned_size(), [&](index_t i) {
      typename M::vec acc = M::vec::Zero();
      pairs.for_each(i, x, x, [&](const auto& pr) {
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

}  // namespace terms
}  // namespace sphmix
