#pragma once
/// \file
/// Probes: SPH interpolation of mixture fields at arbitrary points, for profiles and gauges.
/// They read the halo and volumes of the last rate evaluation, so call the stepping policy's
/// evaluate(m) first when the state has moved since (the integrator drops the halo at the end
/// of every step); the search itself is done afresh on the current positions.

#include <sphmix/neighbour/cell_list.hpp>
#include <sphmix/operators/sph.hpp>
#include <sphmix/physics/mixture.hpp>

#include <vector>

namespace sphmix {

/// Pore water pressure [Pa] at each point: Shepard interpolation over the water particles,
/// ghosts included, so that walls and drained boundaries are represented.
template <class M>
std::vector<typename M::scalar_type> probe_water_pressure(const M& m, const std::vector<typename M::vec>& points) {
  std::vector<typename M::scalar_type> out;
  CellList<M::dim, typename M::scalar_type> cells(m.kernel.support_radius());
  cells.build(m.water.template get<field::Position>());
  interpolate(m.kernel, cells, points, m.water_volume, m.water.template get<field::Pressure>(), out,
              Normalisation::shepard);
  return out;
}

/// Points evenly spaced along a segment, both ends included (`count` ≥ 2).
template <int Dim, class T>
std::vector<Vec<Dim, T>> line_points(const Vec<Dim, T>& from, const Vec<Dim, T>& to, index_t count) {
  std::vector<Vec<Dim, T>> p(count);
  for (index_t k = 0; k < count; ++k) {
    const T s = count > 1 ? T(k) / T(count - 1) : T(0);
    p[k] = from + s * (to - from);
  }
  return p;
}

}  // namespace sphmix
