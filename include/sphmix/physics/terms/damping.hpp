#pragma once
/// \file
/// Mass-proportional damping, for dynamic relaxation.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

namespace sphmix {
namespace terms {

/// dv/dt += −c v, with its own c [1/s] for each phase (0, the default: off). It takes energy
/// out at the rate c m v² and so drives a loaded body to its static equilibrium. It is not a
/// physical law: use it to reach a rest state (a block settling on a floor, a geostatic stage),
/// then set it back to 0. A mode of angular frequency ω is critically damped by c = 2ω; the
/// fundamental mode of a layer of height H on a rigid base has ω = (π/2) c_p/H, c_p the
/// skeleton's P-wave speed √(M/ρ_s). Explicit: stable for c Δt < 2, far above the critical
/// damping of any mode the time step resolves.
struct Damping {
  static constexpr const char* name = "damping";
  static constexpr TermHooks hooks = TermHooks::none;
  double soil = 0;   ///< c of the skeleton [1/s], >= 0
  double water = 0;  ///< c of the water [1/s], >= 0

  template <class M>
  void accumulate(M& m) const {
    using T = typename M::scalar_type;
    if (soil > 0) {
      const auto& v = m.soil.template get<field::Velocity>();
      const T c = T(soil);
      parallel_for(
          m.soil.owned_size(), [&](index_t i) { m.soil_acc[i] -= c * v[i]; }, kParallelMinCheap);
    }
    if (water > 0) {
      const auto& v = m.water.template get<field::Velocity>();
      const T c = T(water);
      parallel_for(
          m.water.owned_size(), [&](index_t a) { m.water_acc[a] -= c * v[a]; }, kParallelMinCheap);
    }
  }
};

}  // namespace terms
}  // namespace sphmix
