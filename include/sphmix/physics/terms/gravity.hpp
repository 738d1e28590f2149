#pragma once
/// \file
/// Body force.
/// Conventions (physics/terms.hpp): σ′ tension positive, p compression positive; i, j soil,
/// a, b water; V = m/ρ. Gather loops over owned particles, halo particles as neighbours.

#include <sphmix/physics/mixture.hpp>
#include <sphmix/physics/terms/force_term.hpp>

namespace sphmix {
namespace terms {

/// Body force: dv/dt += g for both phases.
struct Gravity {
  static constexpr const char* name = "gravity";
  static constexpr TermHooks hooks = TermHooks::none;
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
